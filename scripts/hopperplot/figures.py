"""The figures of one run (paper Figs. 2, 5, 7, 8, a snapshot, the flow series; a clog
run's avalanche size distribution P(s) and survival function P(S >= s); the settled pile
coloured by |psi_6| and the psi_6 map in flow, physics.md §6.10), and of a fill folder
(FILL_FIGURES: the pile coloured by |psi_6|).

Each figure is a `prepare_*` function, which reads what the figure needs from a results
file and raises `Skip` (with the reason, one line) when the results cannot support it or
PlotInputError when they are broken, and a `draw_*` function, which draws the prepared
data into a new figure. `plot.py` prepares every figure before it draws any, so broken
input writes nothing. The sweep figures are in `sweep_figures.py`.

Maps (force, packing fraction, velocity) show the hopper's lower part, where the paper's
Figs. 2 and 5 look: the whole width, from the floor to Hb + 1.2 W (or --map-top-mm),
the key area outlined as in every figure of the project.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import readers, style
from .readers import MM, PlotInputError

# Figure sizes in inches (pixels = inches * dpi; savefig keeps them exact).
MAP_SIZE_IN = (5.4, 5.6)
SNAPSHOT_SIZE_IN = (7.0, 6.0)
PROFILES_SIZE_IN = (7.0, 2.9)
COLUMNS_SIZE_IN = (5.4, 4.8)
SERIES_SIZE_IN = (7.0, 3.2)

# Column colours A..E: the palette's first five.
COLUMN_COLORS = style.PALETTE[:5]
COLUMN_NAMES = ("A", "B", "C", "D", "E")
# Contour colours of the force levels, low to high (visible on magma_r's pale and dark ends).
LEVEL_COLORS = tuple(style.OKABE_ITO[c] for c in ("sky", "green", "blue", "purple", "vermillion"))


class Skip(Exception):
    """The results cannot support this figure; the message says why (one line)."""


@dataclass
class Options:
    dpi: int = 150
    force_levels: tuple[float, ...] = (10.0, 35.0, 50.0)  # m_S g* (physics.md §6.4: arch 35, 50; flat line 10)
    speed_levels: tuple[float, ...] = (0.015, 0.03, 0.045, 0.06)  # m/s: Fig. 5's labels (stagnant, far field, key area)
    map_top_mm: float | None = None  # top of the maps; None: Hb + 1.2 W


# --- helpers ---------------------------------------------------------------------------
def _absent(rf: readers.ResultsFile, name: str) -> Skip:
    why = " (schema 1 results carry the flow series only)" if rf.schema_version < 2 else ""
    return Skip(f"{rf.path} has no \"{name}\" measurement{why}")


def estimate(m: dict | None, key: str) -> tuple[float, float] | None:
    """(mean, stderr) of measurement m's estimate `key`; None if absent or NaN."""
    e = (m or {}).get("estimates", {}).get(key)
    if not isinstance(e, dict) or e.get("mean") is None or not np.isfinite(e["mean"]):
        return None
    err = e.get("stderr")
    return float(e["mean"]), float(err) if err is not None else float("nan")


def profile(m: dict, key: str) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    p = m.get("profiles", {}).get(key)
    if not isinstance(p, dict):
        return None
    x, mean = np.asarray(p.get("x", []), float), np.asarray(p.get("mean", []), float)
    err = np.asarray(p.get("stderr", [np.nan] * len(mean)), float)
    if len(x) != len(mean) or len(err) != len(mean):
        raise PlotInputError(f"profiles.{key}: x, mean and stderr have {len(x)}, {len(mean)}, {len(err)} entries")
    return x, mean, err


def _fields(rf: readers.ResultsFile, array: str, cache: dict):
    if "fields" not in cache:
        cache["fields"] = readers.read_fields(rf)
    f, why = cache["fields"]
    if f is None:
        raise Skip(why)
    if array not in f.arrays:
        raise Skip(f"{rf.path}: fields has no \"{array}\" array (has {', '.join(f.arrays)})")
    if f.nx < 2 or f.ny < 2:
        raise Skip(f"{rf.path}: the fields grid is {f.nx} x {f.ny} cells, too small for a map")
    if not np.isfinite(f.arrays[array]).any():
        raise Skip(f"{rf.path}: fields \"{array}\" is NaN in every cell (no samples?)")
    return f


def map_window_mm(h: readers.Hopper, f: readers.Fields, top_mm: float | None) -> tuple[float, float, float, float]:
    x0, x1, y0, y1 = f.extent_mm
    top = top_mm if top_mm is not None else (h.baffle_height_m + 1.2 * h.width_m) * MM
    return x0, x1, y0, min(y1, max(top, y0 + f.cell_mm))


def _window_rows(f: readers.Fields, window) -> slice:
    """The grid rows inside the window (so streamlines and colour scales see only those)."""
    _, yc = f.centres_mm()
    inside = np.nonzero(yc <= window[3])[0]
    return slice(0, int(inside[-1]) + 1 if len(inside) else f.ny)


def map_image(ax, rf, f, values, window, cmap_name, norm, bad_color=style.NAN_COLOR):
    """A grid drawn over the hopper (walls, baffles, key area) in the window, equal aspect, x
    labelled; the image, for a colour bar. One map's or one panel of map_panels.py's."""
    import matplotlib

    cmap = matplotlib.colormaps[cmap_name].copy()
    cmap.set_bad(bad_color)
    im = ax.imshow(np.ma.masked_invalid(values), origin="lower", extent=f.extent_mm, cmap=cmap, norm=norm,
                   interpolation="nearest", zorder=1)
    style.draw_hopper(ax, rf.hopper)
    ax.set_xlim(window[0], window[1])
    ax.set_ylim(window[2], window[3])
    ax.set_aspect("equal")
    ax.set_xlabel(style.LABELS["x"])
    return im


def _draw_map(fig, ax, rf, f, values, window, cmap_name, norm, extend, cb_label, bad_color=style.NAN_COLOR):
    im = map_image(ax, rf, f, values, window, cmap_name, norm, bad_color)
    ax.set_ylabel(style.LABELS["y"])
    cb = fig.colorbar(im, ax=ax, extend=extend, shrink=0.9)
    cb.set_label(cb_label)
    return im


def _contour(ax, x, y, z, levels, colors, lw):
    """Contour lines; levels outside the data draw nothing, without matplotlib's warning."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return ax.contour(x, y, np.ma.masked_invalid(z), levels=levels, colors=colors, linewidths=lw, zorder=3)


def _label_contours(ax, cs, fmt) -> None:
    """Contour labels in the line's colour on a white halo: legible over any colour map."""
    from matplotlib import patheffects

    for t in ax.clabel(cs, fmt=fmt, fontsize=style.FONT_SIZE - 1, inline_spacing=3):
        t.set_path_effects([patheffects.withStroke(linewidth=3.0, foreground="white")])
        t.set_fontweight("bold")


def _run_title(rf: readers.ResultsFile) -> str:
    g = rf.scene.get("grains", {})
    return (f"{style.engine_title(rf.engine)}: D = {rf.hopper.outlet_m * MM:g} mm, "
            f"$X_B$ = {g.get('big_mass_fraction', float('nan')):g}, $\\gamma$ = {rf.hopper.size_ratio:g}")


def _norm_from(values: np.ndarray, lo_pct: float | None, hi_pct: float, floor: float = 0.0):
    from matplotlib.colors import Normalize

    v = values[np.isfinite(values)]
    hi = float(np.percentile(v, hi_pct)) if v.size else 1.0
    lo = float(np.percentile(v, lo_pct)) if (v.size and lo_pct is not None) else floor
    return Normalize(lo, hi if hi > lo else lo + 1.0)


def force_norm(values: np.ndarray, levels):
    """The force maps' colour scale: the 99.5th percentile, raised so that the top level near
    the data (within 1.5x of it) stays inside the scale."""
    norm = _norm_from(values, None, 99.5)
    near = [v for v in levels if v <= 1.5 * norm.vmax]
    if near:
        norm.vmax = max(norm.vmax, 1.15 * max(near))
    return norm


def force_level_colors(n: int) -> list:
    return [LEVEL_COLORS[k % len(LEVEL_COLORS)] for k in range(n)]


def speed_level_colors(n: int) -> list:
    return [LEVEL_COLORS[(k + 3) % len(LEVEL_COLORS)] for k in range(n)]


def streamlines(ax, xc, yc, vx, vy, density: float, lw: float) -> None:
    """The velocity field's streamlines over the cells with grains (blank cells masked)."""
    bad = ~(np.isfinite(vx) & np.isfinite(vy))
    if len(xc) > 1 and len(yc) > 1:
        ax.streamplot(xc, yc, np.ma.masked_array(np.where(bad, 0.0, vx), mask=bad),
                      np.ma.masked_array(np.where(bad, 0.0, vy), mask=bad), color=style.STREAM_COLOR,
                      density=density, linewidth=lw, arrowsize=lw, zorder=2)


# The force map's per-grain scalars (measure/fields.hpp, physics.md §6.4): title and colour-bar words.
FORCE_SCALAR_TEXT = {
    "mean_grain_contact": ("mean grain-grain contact force per grain", "mean grain-grain contact force"),
    "sum_all_contacts": ("sum of all contact forces per grain, walls incl.", "sum of contact forces"),
}


# --- paper Fig. 2: contact-force map with the arch contours ---------------------------
def prepare_force_map(rf, opt: Options, cache: dict) -> dict:
    f = _fields(rf, "force_mS_gstar", cache)
    return {"rf": rf, "f": f, "window": map_window_mm(rf.hopper, f, opt.map_top_mm)}


def draw_force_map(d: dict, opt: Options):
    rf, f, window = d["rf"], d["f"], d["window"]
    force = f.arrays["force_mS_gstar"]
    rows = _window_rows(f, window)
    norm = force_norm(force[rows], opt.force_levels)
    fig, axes = style.new_figure(width_in=MAP_SIZE_IN[0], height_in=MAP_SIZE_IN[1])
    ax = axes[0, 0]
    title_word, cb_word = FORCE_SCALAR_TEXT.get(f.force_scalar, (f.force_scalar, f.force_scalar))
    _draw_map(fig, ax, rf, f, force, window, style.FORCE_CMAP, norm, "max",
              f"{cb_word} [$m_S\\,g^*$]")
    xc, yc = f.centres_mm()
    levels = sorted(opt.force_levels)
    cs = _contour(ax, xc, yc, force, levels, force_level_colors(len(levels)), 1.6)
    _label_contours(ax, cs, "%g")
    ax.set_title(f"{_run_title(rf)}\n{title_word} / $m_S\\,g^*$\n"
                 f"contours {', '.join(f'{v:g}' for v in levels)} $m_S\\,g^*$; {f.samples} samples",
                 fontsize=style.FONT_SIZE)
    return fig


# --- paper Fig. 5: packing fraction and velocity maps ---------------------------------
def prepare_packing_map(rf, opt: Options, cache: dict) -> dict:
    f = _fields(rf, "packing_fraction", cache)
    return {"rf": rf, "f": f, "window": map_window_mm(rf.hopper, f, opt.map_top_mm),
            "key": estimate(rf.measurement("key_area"), "packing_fraction")}


def draw_packing_map(d: dict, opt: Options):
    rf, f, window = d["rf"], d["f"], d["window"]
    phi = f.arrays["packing_fraction"]
    rows = _window_rows(f, window)
    # Scale from the grains' cells (> 0.3) so the empty jet below the outlet does not flatten it.
    sel = phi[rows]
    norm = _norm_from(np.where(sel > 0.3, sel, np.nan), 1, 99.5)
    fig, axes = style.new_figure(width_in=MAP_SIZE_IN[0], height_in=MAP_SIZE_IN[1])
    ax = axes[0, 0]
    _draw_map(fig, ax, rf, f, phi, window, style.PACKING_CMAP, norm, "both", style.LABELS["packing"])
    key = d["key"]
    sub = f"key area $\\phi$ = {key[0]:.3f} $\\pm$ {key[1]:.3f}" if key else f"{f.samples} samples"
    ax.set_title(f"{_run_title(rf)}\n{sub}", fontsize=style.FONT_SIZE)
    return fig


def prepare_velocity_map(rf, opt: Options, cache: dict) -> dict:
    f = _fields(rf, "vx_m_s", cache)
    _fields(rf, "vy_m_s", cache)
    return {"rf": rf, "f": f, "window": map_window_mm(rf.hopper, f, opt.map_top_mm)}


def draw_velocity_map(d: dict, opt: Options):
    rf, f, window = d["rf"], d["f"], d["window"]
    rows = _window_rows(f, window)
    vx, vy = f.arrays["vx_m_s"][rows], f.arrays["vy_m_s"][rows]
    speed = np.hypot(vx, vy)
    norm = _norm_from(speed, None, 99.0)
    fig, axes = style.new_figure(width_in=MAP_SIZE_IN[0], height_in=MAP_SIZE_IN[1])
    ax = axes[0, 0]
    full = np.full((f.ny, f.nx), np.nan)
    full[rows] = speed
    _draw_map(fig, ax, rf, f, full, window, style.SPEED_CMAP, norm, "max", style.LABELS["speed"])
    xc, yc = f.centres_mm()
    streamlines(ax, xc, yc[rows], vx, vy, 1.1, 0.7)
    levels = sorted(opt.speed_levels)
    cs = _contour(ax, xc, yc[rows], speed, levels, speed_level_colors(len(levels)), 1.5)
    _label_contours(ax, cs, lambda s: f"{s:g} m/s")
    ax.set_title(f"{_run_title(rf)}\nspeed, streamlines; contours {', '.join(f'{s:g}' for s in levels)} m/s",
                 fontsize=style.FONT_SIZE)
    return fig


# --- psi_6 (physics.md §6.10): the settled pile per grain, and the map in flow ----------
PILE_WIDTH_IN = 6.0


def _scene_name(rf: readers.ResultsFile) -> str:
    from pathlib import Path

    src = str(rf.results.get("scene", {}).get("source") or rf.path)
    return Path(src).name


def prepare_pile_psi6(rf, opt: Options, cache: dict) -> dict:
    ps, why = readers.pile_structure(rf)
    if ps is None:
        raise Skip(why)
    if not len(ps.x_m):
        raise Skip(f"{rf.dir}: the pile has no grains")
    m = rf.measurement("structure") or {}
    v = m.get("values", {}) or {}
    # The observer's pile values when the run measured them (measure.structure), else the
    # export's: the same rule over the same region of the same pile.
    nums, origin = {}, "results" if v.get("pile_psi6_local") is not None else "export"
    for k in ("pile_psi6_global", "pile_psi6_local", "pile_crystalline_fraction"):
        nums[k] = float(v[k]) if origin == "results" else ps.number(k)
    packing = ((rf.measurement("bulk_packing") or {}).get("values", {}) or {}).get("packing_fraction")
    g = rf.scene.get("grains", {})
    return {"rf": rf, "ps": ps, "nums": nums, "origin": origin,
            "packing": float(packing) if packing is not None else None,
            "x_b": g.get("big_mass_fraction", float("nan")),
            "x_b_real": (rf.results.get("fill") or {}).get("mass_fraction_big"),
            "fill": ps.meta.get("fill_protocol", ""), "scene_name": _scene_name(rf)}


def draw_pile_psi6(d: dict, opt: Options):
    import textwrap

    from matplotlib.colors import Normalize
    from matplotlib.patches import Rectangle

    rf, ps, h = d["rf"], d["ps"], d["rf"].hopper
    top_m = min(h.height_m, float(np.max(ps.y_m + ps.radius_m)) + 2 * h.small_diameter_m)
    W = h.width_m
    height_in = float(np.clip(PILE_WIDTH_IN * 0.78 * top_m / W + 1.9, 4.0, 11.0))
    fig, axes = style.new_figure(width_in=PILE_WIDTH_IN, height_in=height_in)
    ax = axes[0, 0]
    coll = style.grain_disks(ax, ps.x_m, ps.y_m, ps.radius_m, cmap=style.ORDER_CMAP, norm=Normalize(0.0, 1.0),
                             edgecolor="0.25", lw=0.2)
    coll.set_array(ps.psi6_abs)
    coll.set_gid("grains")
    style.draw_hopper(ax, h)
    x0, y0, x1, y1 = (c * MM for c in ps.bulk_region_m)
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="white", lw=1.2, ls="--", zorder=5,
                           gid="bulk_region"))
    ax.set_xlim(-1.5, W * MM + 1.5)
    ax.set_ylim(-1.5, top_m * MM)
    ax.set_aspect("equal")
    ax.set_xlabel(style.LABELS["x"])
    ax.set_ylabel(style.LABELS["y"])
    cb = fig.colorbar(coll, ax=ax, shrink=0.9)
    cb.set_label(style.LABELS["psi6"])
    n = d["nums"]
    real = f" (poured {d['x_b_real']:.3f})" if isinstance(d["x_b_real"], (int, float)) else ""
    fill = d["fill"] or "defaults"
    packing = f", packing {d['packing']:.3f}" if d["packing"] is not None else ""
    lines = [f"{d['scene_name']}: settled pile, {len(ps.x_m)} grains ({style.engine_name(rf.engine)})",
             f"$X_B$ = {d['x_b']:g}{real}; fill: {fill}",
             f"bulk region (dashed): $\\psi_6$ global {n['pile_psi6_global']:.3f}, local {n['pile_psi6_local']:.3f}, "
             f"crystalline {n['pile_crystalline_fraction']:.3f}{packing}"]
    ax.set_title("\n".join(textwrap.fill(t, 70) for t in lines), fontsize=style.FONT_SIZE - 1)
    return fig


def prepare_psi6_map(rf, opt: Options, cache: dict) -> dict:
    try:
        f = _fields(rf, "psi6_local", cache)
    except Skip as e:
        raise Skip(f"{e} (the psi_6 map needs a run with measure.structure = true)") from None
    bulk = estimate(rf.measurement("structure"), "bulk_psi6_local")
    return {"rf": rf, "f": f, "window": map_window_mm(rf.hopper, f, opt.map_top_mm), "bulk": bulk}


def draw_psi6_map(d: dict, opt: Options):
    from matplotlib.colors import Normalize

    rf, f, window = d["rf"], d["f"], d["window"]
    fig, axes = style.new_figure(width_in=MAP_SIZE_IN[0], height_in=MAP_SIZE_IN[1])
    ax = axes[0, 0]
    _draw_map(fig, ax, rf, f, f.arrays["psi6_local"], window, style.ORDER_CMAP, Normalize(0.0, 1.0), "neither",
              style.LABELS["psi6"], bad_color="white")
    b = d["bulk"]
    sub = (f"observer bulk_psi6_local = {b[0]:.3f} $\\pm$ {b[1]:.3f}; " if b else "") + f"{f.samples} samples"
    ax.set_title(f"{_run_title(rf)}\nmean |psi_6| of the grains centred in each cell\n{sub}",
                 fontsize=style.FONT_SIZE)
    return fig


# --- a snapshot coloured by species ---------------------------------------------------
def prepare_snapshot(rf, opt: Options, cache: dict) -> dict:
    files = rf.snapshot_files()
    if not files:
        raise Skip(f"{rf.dir} has no snapshots ({rf.dir / 'snapshots'}/snap_*.csv)")
    last = max(files, key=readers.snapshot_time_s)
    s = readers.read_snapshot(last)
    t_s, _ = readers.flow_series(rf.results)
    return {"rf": rf, "snap": s, "file": last, "open_s": readers.outlet_open_time_s(rf.hopper, t_s),
            "top_mm": opt.map_top_mm}


def draw_snapshot(d: dict, opt: Options):
    from matplotlib.patches import Patch

    import matplotlib.pyplot as plt

    rf, s, h = d["rf"], d["snap"], d["rf"].hopper
    style.apply_style()
    fig = plt.figure(figsize=SNAPSHOT_SIZE_IN, layout="constrained")
    gs = fig.add_gridspec(2, 2, height_ratios=[1.0, 0.06])  # a bottom row for the legend
    axes = np.array([[fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1])]])
    leg = fig.add_subplot(gs[1, :])
    leg.axis("off")
    fc = np.array(style.SPECIES_COLORS)[np.clip(s.species, 0, 1)]
    for ax in axes[0]:
        style.grain_disks(ax, s.x_m, s.y_m, s.radius_m, facecolors=fc)
        style.draw_hopper(ax, h)
        style.set_hopper_view(ax, h)
    # Right: the outlet region enlarged (paper Fig. 1b), the maps' window.
    top = d["top_mm"] if d["top_mm"] is not None else (h.baffle_height_m + 1.2 * h.width_m) * MM
    axes[0, 1].set_ylim(max(0.0, h.baffle_height_m * MM - 0.3 * h.width_m * MM), min(top, h.height_m * MM))
    axes[0, 1].set_title("outlet region")
    when = f"t = {s.t_s - d['open_s']:.3f} s since the outlet opened" if d["open_s"] is not None else f"t = {s.t_s:.3f} s"
    axes[0, 0].set_title(f"{len(s.id)} grains")
    handles = [Patch(fc=c, ec="none", label=f"{n}, d = {dm * MM:.3g} mm") for n, c, dm in
               zip(style.SPECIES_NAMES, style.SPECIES_COLORS, (h.small_diameter_m, h.big_diameter_m))]
    handles.append(Patch(fc="none", ec=style.KEY_AREA_COLOR, lw=1.3, label="key area"))
    leg.legend(handles=handles, loc="center", ncols=3, frameon=False, borderaxespad=0)
    fig.suptitle(f"{_run_title(rf)}\n{when} ({d['file'].name})", fontsize=style.FONT_SIZE + 1)
    return fig


# --- paper Fig. 7: key-area angular profiles ------------------------------------------
PROFILE_PANELS = (("normal_velocity", "vn", "normal_velocity"), ("packing_fraction", "phi_key", "packing_fraction"),
                  ("flow_rate", "q_sector", None))


def prepare_key_profiles(rf, opt: Options, cache: dict) -> dict:
    m = rf.measurement("key_area")
    if m is None:
        raise _absent(rf, "key_area")
    panels = []
    for key, label, est in PROFILE_PANELS:
        try:
            p = profile(m, key)
        except PlotInputError as e:
            raise PlotInputError(f"{rf.path}: key_area.{e}") from None
        if p is None or not np.isfinite(p[1]).any():
            raise Skip(f"{rf.path}: key_area has no \"{key}\" profile")
        panels.append((key, label, p, estimate(m, est) if est else None))
    return {"rf": rf, "panels": panels, "Q": estimate(m, "flow_rate")}


def draw_key_profiles(d: dict, opt: Options):
    fig, axes = style.new_figure(1, 3, width_in=PROFILES_SIZE_IN[0], height_in=PROFILES_SIZE_IN[1])
    for ax, (key, label, (x, mean, err), est), tag in zip(axes[0], d["panels"], "abc"):
        ax.errorbar(x, mean, yerr=np.nan_to_num(err), fmt="o-", ms=4, capsize=2, lw=1.2, color=style.SPECIES_COLORS[0])
        if est is not None:
            ax.axhline(est[0], color=style.MUTED_COLOR, ls="--", lw=1.0, label="key-area mean")
        ax.set_xlabel(style.LABELS["theta_deg"])
        ax.set_ylabel(style.LABELS[label])
        ax.set_xlim(0, 180)
        ax.set_xticks([0, 45, 90, 135, 180])
        ax.set_title(f"({tag})", loc="left", fontsize=style.FONT_SIZE)
    q = d["Q"]
    qsum = float(np.nansum(d["panels"][2][2][1]))
    # The sectors' contributions sum to the key-area Q (physics.md §6.2): shown as a check.
    axes[0, 2].text(0.5, 0.04, f"$\\Sigma q$ = {qsum:.0f}" + (f"\nQ = {q[0]:.0f} $\\pm$ {q[1]:.0f}" if q else ""),
                    transform=axes[0, 2].transAxes, ha="center", va="bottom", fontsize=style.FONT_SIZE - 1)
    if d["panels"][0][3] is not None:
        axes[0, 0].legend(loc="lower center", frameon=False)
    fig.suptitle(_run_title(d["rf"]), fontsize=style.FONT_SIZE)
    return fig


# --- paper Fig. 8: column velocities against height, H_c ------------------------------
def prepare_columns(rf, opt: Options, cache: dict) -> dict:
    m = rf.measurement("columns")
    if m is None:
        raise _absent(rf, "columns")
    cols = []
    for k, name in enumerate(COLUMN_NAMES):
        try:
            p = profile(m, f"vy_{name}")
        except PlotInputError as e:
            raise PlotInputError(f"{rf.path}: columns.{e}") from None
        if p is not None and np.isfinite(p[1]).any():
            cols.append((k, name, p))
    if not cols:
        raise Skip(f"{rf.path}: columns has none of the profiles vy_A..vy_E")
    centres = m.get("extra", {}).get("centres_mm_from_axis")
    return {"rf": rf, "cols": cols, "hc": readers.critical_height(rf),
            "centres": centres if isinstance(centres, list) and len(centres) == len(COLUMN_NAMES) else None}


def draw_columns(d: dict, opt: Options):
    fig, axes = style.new_figure(width_in=COLUMNS_SIZE_IN[0], height_in=COLUMNS_SIZE_IN[1])
    ax = axes[0, 0]
    for k, name, (height, vy, err) in d["cols"]:
        where = f" ({d['centres'][k]:g} mm from the axis)" if d["centres"] else ""
        ax.errorbar(vy, height, xerr=np.nan_to_num(err), fmt="o-", ms=3.5, capsize=2, lw=1.2,
                    color=COLUMN_COLORS[k], label=f"{name}{where}")
    hc = d["hc"]
    if hc is not None and hc.value_mm is not None:
        if hc.lower_bound:  # a bound: an arrow up from it, no error band
            ax.axhline(hc.value_mm, color="black", ls=":", lw=1.2, label=hc.label())
            ax.annotate("", xy=(0.92, hc.value_mm + 10), xycoords=("axes fraction", "data"),
                        xytext=(0.92, hc.value_mm), textcoords=("axes fraction", "data"),
                        arrowprops=dict(arrowstyle="->", color="black", lw=1.2), annotation_clip=False)
        else:
            if hc.err_mm is not None:
                ax.axhspan(hc.value_mm - hc.err_mm, hc.value_mm + hc.err_mm, color="0.5", alpha=0.25, lw=0, zorder=0)
            ax.axhline(hc.value_mm, color="black", ls="--", lw=1.2, label=hc.label())
    else:
        ax.plot([], [], " ", label=hc.label() if hc is not None else "$H_c$: not found")
    ax.axvline(0.0, color="0.7", lw=0.8, zorder=0)
    ax.set_xlabel(style.LABELS["vy"])
    ax.set_ylabel(style.LABELS["height"])
    ax.legend(loc="best", frameon=False, fontsize=style.FONT_SIZE - 2)
    ax.set_title(_run_title(d["rf"]), fontsize=style.FONT_SIZE)
    return fig


# --- the outlet flow-rate series ------------------------------------------------------
def prepare_flow_series(rf, opt: Options, cache: dict) -> dict:
    t_s, q = readers.flow_series(rf.results)
    if not len(t_s) or len(q) != len(t_s):
        raise Skip(f"{rf.path}: no outlet flow-rate series ({len(t_s)} times, {len(q)} values)")
    if rf.schema_version >= 2:
        m = rf.measurement("outlet_flow") or {}
        est = (m.get("estimates", {}).get("flow_rate") or {})
        clogged = (m.get("values", {}).get("clogged") or 0) == 1
        key = rf.measurement("key_area")
        key_q = (key or {}).get("series", {}).get("flow_rate", {}).get("values")
        key_q = np.asarray(key_q, float) if key_q is not None and len(key_q) == len(t_s) else None
    else:
        est = rf.results.get("summary", {}).get("outlet_flow_rate") or {}
        clogged, key_q = False, None
    open_s = readers.outlet_open_time_s(rf.hopper, t_s)
    return {"rf": rf, "t": t_s - open_s, "q": q, "est": est, "clogged": clogged, "key_q": key_q}


def draw_flow_series(d: dict, opt: Options):
    fig, axes = style.new_figure(width_in=SERIES_SIZE_IN[0], height_in=SERIES_SIZE_IN[1])
    ax = axes[0, 0]
    t = d["t"]
    ax.plot(t, d["q"], color=style.SPECIES_COLORS[0], lw=1.0, label="outlet, per sample")
    if d["key_q"] is not None:
        ax.plot(t, d["key_q"], color=style.SPECIES_COLORS[1], lw=0.9, alpha=0.8, label="key area, per sample")
    est = d["est"]
    mean, err = est.get("mean"), est.get("stderr")
    if mean is not None and np.isfinite(mean):
        e = err if err is not None and np.isfinite(err) else 0.0
        ax.axhspan(mean - e, mean + e, color="black", alpha=0.2, lw=0)
        steady = est.get("steady")
        ax.axhline(mean, color="black", ls="--", lw=1.2,
                   label=f"block mean {mean:.0f} $\\pm$ {e:.0f}" + ("" if steady is None else
                                                                     (", steady" if steady else ", not steady")))
    ax.set_xlabel(style.LABELS["t_open"])
    ax.set_ylabel(style.LABELS["flow_rate"])
    ax.set_ylim(bottom=0)
    ax.legend(loc="lower right", frameon=True, framealpha=0.85, ncols=3 if d["key_q"] is not None else 2,
              fontsize=style.FONT_SIZE - 2)
    ax.set_title(_run_title(d["rf"]) + (": CLOGGED" if d["clogged"] else ""), fontsize=style.FONT_SIZE)
    return fig


# --- a clog run's avalanches (physics.md §6.6) -------------------------------------------
AVALANCHE_SIZE_IN = (5.4, 3.8)


def prepare_avalanches(rf, opt: Options, cache: dict) -> dict:
    if "avalanches" not in cache:
        cache["avalanches"] = readers.read_avalanches(rf.results, str(rf.path))
    a = cache["avalanches"]
    if a is None:
        unclog = rf.scene.get("clog", {}).get("unclog", "none")
        why = "not a clog run (clog.unclog = none)" if unclog == "none" else "fewer than 2 complete avalanches"
        raise Skip(f"{rf.path}: no avalanche statistics: {why}")
    return {"rf": rf, "a": a}


def _mean_label(a: readers.Avalanches) -> str:
    cut = " (cut at 1 grain)" if a.ci_clamped else ""
    return f"<s> = {a.mean:.3g}, 95 % CI [{a.ci[0]:.3g}{cut}, {a.ci[1]:.3g}]"


def size_bins(sizes: np.ndarray, max_bins: int = 25) -> np.ndarray:
    """Bin edges at half-integers, one grain wide up to max_bins bins, wider beyond."""
    lo, hi = int(sizes.min()), int(sizes.max())
    w = max(1, int(np.ceil((hi - lo + 1) / max_bins)))
    return lo - 0.5 + w * np.arange(int(np.ceil((hi - lo + 1) / w)) + 1)


def draw_avalanche_sizes(d: dict, opt: Options):
    """P(s), the fraction of avalanches per grain of size, on a log axis (an exponential tail
    is a line), with Poisson error bars, <s> and its interval, and the fitted tail's P(s)."""
    a: readers.Avalanches = d["a"]
    n = len(a.sizes)
    edges = size_bins(a.sizes)
    counts, _ = np.histogram(a.sizes, edges)
    w = edges[1] - edges[0]
    mid = 0.5 * (edges[:-1] + edges[1:])
    on = counts > 0
    fig, axes = style.new_figure(width_in=AVALANCHE_SIZE_IN[0], height_in=AVALANCHE_SIZE_IN[1])
    ax = axes[0, 0]
    p, err = counts / (n * w), np.sqrt(counts) / (n * w)
    ax.errorbar(mid[on], p[on], yerr=err[on], xerr=w / 2, fmt="o", ms=4, color=style.SPECIES_COLORS[0], capsize=2,
                label=f"{n} avalanches (error: sqrt of the count)")
    ax.axvspan(a.ci[0], a.ci[1], color=style.MUTED_COLOR, alpha=0.18, lw=0, gid="mean_ci")
    ax.axvline(a.mean, color="black", ls="--", lw=1.2, label=_mean_label(a), gid="mean")
    low = float(np.min(p[on]))
    if a.tail_scale:
        # The geometric law's P(S = s) = P(S >= s0) (1 - q) q^(s - s0), q = exp(-1/s_tail).
        from .clog_figures import tail_curve

        xs, ps = tail_curve(a.survival_size, a.survival_p, a.tail_start, a.tail_scale, a.sizes.max() + 1, 120)
        ps = ps * (1 - np.exp(-1 / a.tail_scale))
        ax.plot(xs, ps, color=style.SPECIES_COLORS[1], lw=1.2,
                label=f"geometric tail from s0 = {a.tail_start:g}: s_tail = {a.tail_scale:.3g}", gid="tail")
        low = min(low, float(ps.min()))
    ax.set_yscale("log")
    top = float(np.max((p + err)[on]))
    ax.set_ylim(low / 3, top * 15)  # room above the data for the legend
    ax.set_xlim(left=0)  # no avalanche is smaller than one grain
    ax.set_xlabel("avalanche size s (grains)")
    ax.set_ylabel("P(s) (fraction per grain of size)")
    ax.legend(loc="upper right", fontsize=style.FONT_SIZE - 2)
    ax.set_title(_run_title(d["rf"]), fontsize=style.FONT_SIZE)
    return fig


def draw_avalanche_survival(d: dict, opt: Options):
    """P(S >= s) at each distinct size (Wilson 95 % bars) on a log axis, with the geometric
    tail fitted by measure/avalanche_stats (s_tail +- its error as a band)."""
    from .clog_figures import tail_curve, wilson_band

    a: readers.Avalanches = d["a"]
    n = len(a.sizes)
    s, p = a.survival_size, a.survival_p
    lo, hi = wilson_band(p, n)
    fig, axes = style.new_figure(width_in=AVALANCHE_SIZE_IN[0], height_in=AVALANCHE_SIZE_IN[1])
    ax = axes[0, 0]
    # P(S >= s) at the distinct sizes s_k holds on (s_{k-1}, s_k]: a step drawn before each point.
    ax.step(s, p, where="pre", color=style.SPECIES_COLORS[0], lw=1.0)
    eb = ax.errorbar(s, p, yerr=[p - lo, hi - p], fmt="o", ms=4, color=style.SPECIES_COLORS[0], capsize=2,
                     label=f"P(S >= s), {n} avalanches (95 % Wilson)")
    eb.lines[0].set_gid("survival")  # the points (tests/plot reads them back)
    if a.tail_scale:
        c = style.SPECIES_COLORS[1]
        xs, ps = tail_curve(s, p, a.tail_start, a.tail_scale, s.max())
        ax.plot(xs, ps, color=c, ls="--", lw=1.4, gid="tail",
                label=f"geometric tail: s_tail = {a.tail_scale:.3g} +- {a.tail_scale_err:.3g} grains\n"
                      f"(from s0 = {a.tail_start:g}, {a.tail_count} sizes)")
        band = [tail_curve(s, p, a.tail_start, max(a.tail_scale + k * a.tail_scale_err, 1e-9), s.max())[1]
                for k in (-1, 1)]
        ax.fill_between(xs, band[0], band[1], color=c, alpha=0.2, lw=0)
    ax.axvline(a.mean, color="black", ls=":", lw=1.0, label=_mean_label(a))
    ax.set_yscale("log")
    ax.set_ylim(top=1.3)
    ax.set_xlabel("avalanche size s (grains)")
    ax.set_ylabel("P(S >= s)")
    ax.legend(loc="lower left", fontsize=style.FONT_SIZE - 2)
    ax.set_title(_run_title(d["rf"]), fontsize=style.FONT_SIZE)
    return fig


# name (the PNG's stem) -> (prepare, draw), in drawing order
RUN_FIGURES = {
    "fig2_force_map": (prepare_force_map, draw_force_map),
    "snapshot_species": (prepare_snapshot, draw_snapshot),
    "fig5_packing_map": (prepare_packing_map, draw_packing_map),
    "fig5_velocity_map": (prepare_velocity_map, draw_velocity_map),
    "fig7_key_area_profiles": (prepare_key_profiles, draw_key_profiles),
    "fig8_columns": (prepare_columns, draw_columns),
    "flow_series": (prepare_flow_series, draw_flow_series),
    "avalanche_sizes": (prepare_avalanches, draw_avalanche_sizes),
    "avalanche_survival": (prepare_avalanches, draw_avalanche_survival),
    "pile_psi6": (prepare_pile_psi6, draw_pile_psi6),
    "fig_psi6_map": (prepare_psi6_map, draw_psi6_map),
}

# A fill folder (hopper fill --out DIR: fill.json, pile.bin): its pile only.
FILL_FIGURES = {"pile_psi6": (prepare_pile_psi6, draw_pile_psi6)}
