"""The figures of a sweep (several runs): Q vs D with Beverloo's law (paper Fig. 3), Q vs
X_B (Fig. 4), key-area v_n and phi vs X_B (Fig. 6), H_c vs X_B (Fig. 9).

Each run is one point. Marks: colour = the group (X_B for Q vs D, D for the X_B plots),
shape = gamma, filled = DEM, open = Box2D; a clogged run (outlet_flow.values.clogged =
1) is a cross of its group's colour.

Beverloo (physics.md §6.7): Q = C sqrt(g*) (D - k d_m)^{3/2}. The curves are the C++ fits of
`beverloo.json` (study/sweep_table.cpp with measure/beverloo_fit.cpp: one fit, one set of
weights, which runs it left out and why), read from beside the results (a run's directory
or the one above it, where `hopper sweep` writes its table). Python does not refit: without
the file, or for a group the file has no fit of, the figure draws the points and says so.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import readers, style
from .figures import Options, Skip, estimate
from .readers import MM

SWEEP_SIZE_IN = (6.4, 4.4)
KEY_SIZE_IN = (6.4, 6.2)
GROUP_COLORS = style.PALETTE
GAMMA_MARKERS = ("o", "s", "^", "D", "v", "P")


@dataclass
class Point:
    """One run of a sweep, as the sweep figures see it."""

    rf: readers.ResultsFile
    d_mm: float
    x_b: float
    gamma: float
    engine: str
    q: tuple[float, float] | None  # (mean, stderr), m_S/s
    q_source: str  # "key area" or "outlet"
    clogged: bool
    vn: tuple[float, float] | None
    phi: tuple[float, float] | None
    hc: tuple[float, float] | None  # mm
    hc_at_top: bool = False  # E and B differ up to the column top: H_c is only a lower bound
    replicas: int = 1  # independent piles pooled into this point (pool_replicas)
    clogged_replicas: int = 0  # replicas of this point left out because they clogged
    error_used: str = "block_one_pile"  # which error Q carries: block_one_pile, between_replicas, block_floor

    @property
    def d_mass_mean_m(self) -> float:
        h = self.rf.hopper
        return self.x_b * h.big_diameter_m + (1.0 - self.x_b) * h.small_diameter_m


def to_point(rf: readers.ResultsFile) -> Point:
    g = rf.scene.get("grains", {})
    x_b = float(g.get("big_mass_fraction", float("nan")))
    # The outlet flow rate (what the sweep's Beverloo fit uses); the key area's where a run has
    # no outlet estimate. Clogged: no grain out, or a clog that ended the run.
    q, source, clogged = None, "outlet", False
    if rf.schema_version >= 2:
        out = rf.measurement("outlet_flow") or {}
        clog = (rf.measurement("clogging") or {}).get("values", {})
        clogged = (out.get("values", {}).get("clogged") or 0) == 1 or (clog.get("clogged_at_end") or 0) == 1
        q = estimate(out, "flow_rate")
        if q is None:
            q, source = estimate(rf.measurement("key_area"), "flow_rate"), "key area"
    else:
        s = rf.results.get("summary", {}).get("outlet_flow_rate")
        q, source = estimate({"estimates": {"q": s}}, "q"), "outlet"
    key = rf.measurement("key_area")
    c = readers.critical_height(rf)
    return Point(hc_at_top=bool(c and c.lower_bound), rf=rf, d_mm=rf.hopper.outlet_m * MM, x_b=x_b, gamma=rf.hopper.size_ratio, engine=rf.engine, q=q,
                 q_source=source, clogged=clogged, vn=estimate(key, "normal_velocity"),
                 phi=estimate(key, "packing_fraction"),
                 hc=(c.value_mm, c.err_mm if c.err_mm is not None else float("nan"))
                 if c is not None and c.value_mm is not None else None)


# --- replicas: one point per sweep point, with the pooled error -----------------------------
def pool(values: list[float], errs: list[float]) -> tuple[float, float, str]:
    """(mean, error, error_used) of N replicas: measure/replica_stats.cpp's rule (physics.md
    §6.11), the same numbers as the sweep table's point_flow (tests/plot checks it). Values that
    are not finite are left out; errors that are not finite and positive enter no block mean.
    N = 1: the block error ("block_one_pile", or "none" without one); N >= 2: max(between-replica
    standard error, mean block error / sqrt(N)); N = 0: NaN, "none"."""
    pairs = [(v, e) for v, e in zip(values, errs) if v is not None and math.isfinite(v)]
    n = len(pairs)
    if n == 0:
        return float("nan"), float("nan"), "none"
    mean = sum(v for v, _ in pairs) / n
    usable = [e for _, e in pairs if e is not None and math.isfinite(e) and e > 0]
    block = sum(usable) / len(usable) if usable else float("nan")
    if n == 1:
        return mean, block, "block_one_pile" if math.isfinite(block) else "none"
    between = math.sqrt(sum((v - mean) ** 2 for v, _ in pairs) / (n - 1)) / math.sqrt(n)
    floor = block / math.sqrt(n)
    if math.isfinite(floor) and floor > between:
        return mean, floor, "block_floor"
    return mean, between, "between_replicas"


def _pooled_pair(members: list[Point], attr: str):
    vals = [getattr(p, attr) for p in members if getattr(p, attr) is not None]
    if not vals:
        return None
    m, e, _ = pool([v[0] for v in vals], [v[1] for v in vals])
    return (m, e) if math.isfinite(m) else None


def pool_replicas(points: list[Point], rows: dict) -> list[Point]:
    """Runs that are replicas of one sweep point (their table rows share "point") become one
    Point over the replicas the C++ pool admits (the row ok, steady, not clogged: study/
    sweep_table.cpp's poolable): Q with the table's pooled error (point_flow), v_n and phi
    pooled here by the same rule. H_c: if any admitted replica's H_c is a lower bound (E and B
    differ up to the column top), the point is one lower bound, the largest; else pooled.
    A point none of whose replicas is admitted stays one mark of its first run (a clogged
    cross, if it clogged). `clogged_replicas` counts the replicas left out for a clog.
    Runs without a table row, or with a row of no pool (older tables), stay as they are."""
    groups: dict = {}
    out = []
    for p in points:
        row = rows.get(str(p.rf.path.resolve()))
        if row is None or not row.get("point") or not isinstance(row.get("point_flow"), dict):
            out.append(p)
            continue
        groups.setdefault(row["point"], []).append((p, row))
    for members in groups.values():
        admitted = [p for p, r in members if r.get("ok", True) and r.get("steady", True) and not r.get("clogged")
                    and not p.clogged]
        if len(members) == 1 or not admitted:
            out.append(members[0][0])
            continue
        base = admitted[0]
        pf = members[0][1]["point_flow"]
        if pf.get("mean") is not None and pf.get("err") is not None:
            q, used, n = (float(pf["mean"]), float(pf["err"])), str(pf.get("error_used", "")), int(pf.get("replicas") or 0)
        else:  # a table without the pooled Q: the same rule here
            m, e, used = pool([p.q[0] for p in admitted if p.q], [p.q[1] for p in admitted if p.q])
            q, n = (m, e), len(admitted)
        bounds = [p for p in admitted if p.hc is not None and p.hc_at_top]
        hc = (max(bounds, key=lambda p: p.hc[0]).hc[0], float("nan")) if bounds else _pooled_pair(admitted, "hc")
        out.append(Point(rf=base.rf, d_mm=base.d_mm, x_b=base.x_b, gamma=base.gamma, engine=base.engine, q=q,
                         q_source=base.q_source, clogged=False, vn=_pooled_pair(admitted, "vn"),
                         phi=_pooled_pair(admitted, "phi"), hc=hc, hc_at_top=bool(bounds), replicas=n,
                         error_used=used, clogged_replicas=sum(1 for p, r in members if p.clogged or r.get("clogged"))))
    return out


# --- marks ---------------------------------------------------------------------------
class Marks:
    """Colour per group value, marker per gamma, filled DEM / open Box2D, one legend."""

    def __init__(self, points: list[Point], group_of):
        self.groups = sorted({group_of(p) for p in points})
        self.gammas = sorted({p.gamma for p in points})
        self.engines = sorted({p.engine for p in points})
        self.group_of = group_of

    def color(self, p: Point) -> str:
        return GROUP_COLORS[self.groups.index(self.group_of(p)) % len(GROUP_COLORS)]

    def style(self, p: Point) -> dict:
        c = self.color(p)
        if p.clogged:
            return dict(marker="x", color=c, mfc=c, mec=c, ms=8, mew=2.0, ls="none")
        marker = GAMMA_MARKERS[self.gammas.index(p.gamma) % len(GAMMA_MARKERS)]
        open_ = p.engine == "box2d"
        return dict(marker=marker, color=c, mec=c, mfc="white" if open_ else c, ms=7, mew=1.5, ls="none")

    def legend_extras(self, ax, clogged: bool, fitted: bool = False) -> list:
        """Proxy handles that explain the shape and fill (only where they vary)."""
        from matplotlib.lines import Line2D

        h = []
        if len(self.gammas) > 1:
            h += [Line2D([], [], marker=GAMMA_MARKERS[k % len(GAMMA_MARKERS)], color=style.MUTED_COLOR, ls="none",
                         label=f"$\\gamma$ = {g:g}") for k, g in enumerate(self.gammas)]
        if len(self.engines) > 1:
            h += [Line2D([], [], marker="o", color=style.MUTED_COLOR, mfc=style.MUTED_COLOR, ls="none", label="filled: DEM"),
                  Line2D([], [], marker="o", color=style.MUTED_COLOR, mfc="white", ls="none", label="open: Box2D")]
        if clogged:
            h.append(Line2D([], [], marker="x", color=style.MUTED_COLOR, mew=2, ls="none", label="clogged (not fitted)" if fitted else "clogged"))
        return h


def _errorbar(ax, x, y, yerr, st):
    e = yerr if yerr is not None and math.isfinite(yerr) else 0.0
    ax.errorbar([x], [y], yerr=[e], capsize=3, elinewidth=1.0, **st)


def _distinct(values) -> int:
    return len({round(v, 9) for v in values if math.isfinite(v)})


# --- Beverloo: the C++ fit -----------------------------------------------------------------
def find_beverloo_json(points: list[Point]) -> Path | None:
    """The beverloo.json beside the runs: in a run's directory or the one above it."""
    for p in points:
        for d in (p.rf.dir, p.rf.dir.parent):
            if (d / "beverloo.json").is_file():
                return (d / "beverloo.json").resolve()
    return None


# --- figures ---------------------------------------------------------------------------
def error_note(points: list[Point]) -> str:
    """Which error the marks carry: one run's blocks, or pooled over N piles (physics.md §6.11)."""
    n = sorted({p.replicas for p in points})
    clogged = sum(p.clogged_replicas for p in points)
    tail = f"; {clogged} clogged replica(s) left out" if clogged else ""
    if n == [1]:
        return "errors: one run's blocks (one pile per point)" + tail
    span = f"{n[0]}" if len(n) == 1 else f"{n[0]}-{n[-1]}"
    return f"errors: {span} piles per point, pooled (between piles, or the block floor){tail}"


def _q_note(points: list[Point]) -> str:
    src = sorted({p.q_source for p in points if p.q is not None})
    q = "Q: " + (" and ".join(src)) + (" flow rate" if len(src) == 1 else " flow rates (outlet where measured)")
    return q + "\n" + error_note(points)


def prepare_q_vs_d(rfs, opt: Options, cache: dict) -> dict:
    pts = [p for p in cache["points"] if p.q is not None]
    if _distinct([p.d_mm for p in pts]) < 2:
        raise Skip(f"needs runs of at least two outlet widths D with a flow rate (got "
                   f"{_distinct([p.d_mm for p in pts])})")
    bj = find_beverloo_json(pts)
    file_fits = readers.read_beverloo(bj) if bj else []
    groups: dict = {}
    for p in pts:
        groups.setdefault((p.x_b, p.gamma, p.engine), []).append(p)
    fits = {key: next((f for f in file_fits if f.matches(key[2], key[0], key[1])), None) for key in groups}
    return {"points": pts, "groups": groups, "fits": fits, "file": bj}


def draw_q_vs_d(d: dict, opt: Options):
    fig, axes = style.new_figure(width_in=SWEEP_SIZE_IN[0], height_in=SWEEP_SIZE_IN[1])
    ax = axes[0, 0]
    pts = d["points"]
    marks = Marks(pts, lambda p: p.x_b)
    from matplotlib.lines import Line2D

    handles = []
    d_max = max(p.d_mm for p in pts)
    for key, g in sorted(d["groups"].items()):
        x_b, gamma, engine = key
        for p in g:
            _errorbar(ax, p.d_mm, p.q[0], p.q[1], marks.style(p))
        fit = d["fits"].get(key)
        c = marks.color(g[0])
        label = f"$X_B$ = {x_b:g}" + (f", $\\gamma$ = {gamma:g}" if len(marks.gammas) > 1 else "") + \
                (f", {style.engine_name(engine)}" if len(marks.engines) > 1 else "")
        if fit is not None:
            g_star, dm_mm = g[0].rf.hopper.g_star_m_s2, fit.d_mm
            dd = np.linspace(max(fit.k * dm_mm, 0.0) + 1e-6, d_max * 1.08, 200)
            qq = fit.c * math.sqrt(g_star) * (np.clip(dd - fit.k * dm_mm, 0, None) / MM) ** 1.5
            ax.plot(dd, qq, ls=":" if engine == "dem" else "-.", color=c, lw=1.4)
            kerr = f" $\\pm$ {fit.k_err:.2f}" if math.isfinite(fit.k_err) else ""
            label += f": k = {fit.k:.2f}{kerr}"
        elif d["file"]:
            label += f" (no fit in {d['file'].name})"
        shown = next((p for p in g if not p.clogged), g[0])
        handles.append(Line2D([], [], color=c, ls="none" if fit is None else ":" if engine == "dem" else "-.",
                              **{k: v for k, v in marks.style(shown).items() if k not in ("ls", "color")}, label=label))
    ax.set_xlabel(style.LABELS["D"])
    ax.set_ylabel(style.LABELS["Q"])
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    handles += marks.legend_extras(ax, any(p.clogged for p in pts), fitted=d["file"] is not None)
    ax.legend(handles=handles, loc="upper left", frameon=False, fontsize=style.FONT_SIZE - 2)
    src = (f"Beverloo $Q = C\\sqrt{{g^*}}(D - k\\,d_m)^{{3/2}}$: C++ fit of {d['file'].name}" if d["file"] else
           "no beverloo.json beside the runs: no Beverloo fit drawn")
    ax.set_title(f"{src}\n{_q_note(pts)}", fontsize=style.FONT_SIZE - 1)
    return fig


def _vs_xb(pts: list[Point], value, ax, marks: Marks, label_of):
    """Points (and thin lines per group, X_B order) of value(p) = (mean, err) vs X_B."""
    groups: dict = {}
    for p in pts:
        groups.setdefault((marks.group_of(p), p.gamma, p.engine), []).append(p)
    for key, g in sorted(groups.items()):
        g = sorted(g, key=lambda p: p.x_b)
        ok = [p for p in g if not p.clogged]
        c = marks.color(g[0])
        if len(ok) > 1:
            ax.plot([p.x_b for p in ok], [value(p)[0] for p in ok], color=c, lw=0.9, alpha=0.6,
                    ls="-" if key[2] == "dem" else "--")
        for p in g:
            _errorbar(ax, p.x_b, value(p)[0], value(p)[1], marks.style(p))
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=GROUP_COLORS[k % len(GROUP_COLORS)], marker="o", ls="-", label=label_of(v))
               for k, v in enumerate(marks.groups)]
    return handles + marks.legend_extras(ax, any(p.clogged for p in pts))


def _need_xb(pts: list[Point], what: str):
    n = _distinct([p.x_b for p in pts])
    if n < 2:
        raise Skip(f"needs runs of at least two mixtures X_B with {what} (got {n})")


def _d_gamma(p: Point):
    return p.d_mm


def prepare_q_vs_xb(rfs, opt: Options, cache: dict) -> dict:
    pts = [p for p in cache["points"] if p.q is not None]
    _need_xb(pts, "a flow rate")
    return {"points": pts}


def draw_q_vs_xb(d: dict, opt: Options):
    fig, axes = style.new_figure(width_in=SWEEP_SIZE_IN[0], height_in=SWEEP_SIZE_IN[1])
    ax = axes[0, 0]
    pts = d["points"]
    marks = Marks(pts, _d_gamma)
    handles = _vs_xb(pts, lambda p: p.q, ax, marks, lambda v: f"D = {v:g} mm")
    ax.set_xlabel(style.LABELS["XB"])
    ax.set_ylabel(style.LABELS["Q"])
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, fontsize=style.FONT_SIZE - 2)
    ax.set_title(_q_note(pts), fontsize=style.FONT_SIZE - 1)
    return fig


def prepare_key_vs_xb(rfs, opt: Options, cache: dict) -> dict:
    # A clogged run's key area is a static arch, not a flow: left out (its Q is in sweep_Q_vs_XB).
    pts = [p for p in cache["points"] if p.vn is not None and p.phi is not None and not p.clogged]
    if not pts:
        raise Skip("no flowing run has a \"key_area\" measurement with normal_velocity and packing_fraction")
    _need_xb(pts, "a key-area measurement")
    return {"points": pts}


def draw_key_vs_xb(d: dict, opt: Options):
    fig, axes = style.new_figure(2, 1, width_in=KEY_SIZE_IN[0], height_in=KEY_SIZE_IN[1], sharex=True)
    pts = d["points"]
    marks = Marks(pts, _d_gamma)
    h = _vs_xb(pts, lambda p: p.vn, axes[0, 0], marks, lambda v: f"D = {v:g} mm")
    _vs_xb(pts, lambda p: p.phi, axes[1, 0], marks, lambda v: f"D = {v:g} mm")
    axes[0, 0].set_ylabel(style.LABELS["vn_mean"])
    axes[1, 0].set_ylabel(style.LABELS["phi_key"])
    axes[1, 0].set_xlabel(style.LABELS["XB"])
    axes[0, 0].legend(handles=h, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False,
                      fontsize=style.FONT_SIZE - 2)
    axes[0, 0].set_title("key area (half annulus over the outlet, width $2 d_S$); clogged runs left out\n"
                         + error_note(pts),
                         fontsize=style.FONT_SIZE - 1)
    return fig


def prepare_hc_vs_xb(rfs, opt: Options, cache: dict) -> dict:
    with_hc = [p for p in cache["points"] if p.hc is not None]
    if not with_hc:
        raise Skip("no run has a \"columns\" measurement with a critical height H_c")
    _need_xb(with_hc, "a critical height H_c")
    return {"points": [p for p in with_hc if not p.hc_at_top], "bounds": [p for p in with_hc if p.hc_at_top],
            "all": with_hc}


def draw_hc_vs_xb(d: dict, opt: Options):
    from matplotlib.lines import Line2D

    fig, axes = style.new_figure(width_in=SWEEP_SIZE_IN[0], height_in=SWEEP_SIZE_IN[1])
    ax = axes[0, 0]
    marks = Marks(d["all"], _d_gamma)
    handles = _vs_xb(d["points"], lambda p: p.hc, ax, marks, lambda v: f"D = {v:g} mm") if d["points"] else \
        [Line2D([], [], color=GROUP_COLORS[k % len(GROUP_COLORS)], marker="o", ls="-", label=f"D = {v:g} mm")
         for k, v in enumerate(marks.groups)]
    # Lower bounds (E and B differ up to the column top): an upward arrow from the bound, no error bar.
    for p in d["bounds"]:
        ax.annotate("", xy=(p.x_b, p.hc[0] * 1.08 + 2), xytext=(p.x_b, p.hc[0]),
                    arrowprops=dict(arrowstyle="->", color=marks.color(p), lw=1.4), annotation_clip=False)
        ax.plot([p.x_b], [p.hc[0]], marker="_", ms=12, mew=2, color=marks.color(p), ls="none")
    if d["bounds"]:
        handles.append(Line2D([], [], marker="$\\uparrow$", ms=10, color=style.MUTED_COLOR, ls="none",
                              label="$H_c \\geq$ value: a lower bound (E, B differ up to the column top)"))
    ax.set_xlabel(style.LABELS["XB"])
    ax.set_ylabel(style.LABELS["Hc"])
    ax.legend(handles=handles, loc="best", frameon=False, fontsize=style.FONT_SIZE - 2)
    ax.set_title("mass-to-funnel flow transition height (columns B and E)\n" + error_note(d["all"]),
                 fontsize=style.FONT_SIZE - 1)
    return fig


SWEEP_FIGURES = {
    "sweep_Q_vs_D": (prepare_q_vs_d, draw_q_vs_d),
    "sweep_Q_vs_XB": (prepare_q_vs_xb, draw_q_vs_xb),
    "sweep_key_area_vs_XB": (prepare_key_vs_xb, draw_key_vs_xb),
    "sweep_Hc_vs_XB": (prepare_hc_vs_xb, draw_hc_vs_xb),
}
