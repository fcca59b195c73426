"""Figures of a clogging study (`hopper clog-study`): hopper plot STUDY_DIR... [--out DIR] [--dpi N]
(also python3 -m hopperplot.clog_figures STUDY_DIR... [--out DIR])

- survival_<engine>_xb<X_B>.png: avalanche-size survival functions P(S >= s) per D/d on
  semilog axes, each with its exponential-tail fit (the geometric maximum-likelihood scale
  of measure/avalanche_stats, drawn from the tail start on);
- mean_size.png: <s> against D/d for both engines and mixtures with 95 % intervals and both
  fits (power-law divergence A (R_c - R)^-gamma and B exp(a R^2)) from clogging_study.json;
- arch_<run>.png: the first clog's snapshot (disks to scale) with the arch grains outlined.

One clog run's own figures (avalanche_sizes, avalanche_survival) are run figures
(figures.py, `hopper plot RUN`); they draw the tail with `tail_curve` here, one rule for both.

Reads each STUDY_DIR/clogging_study.json (several are merged) and the run directories beside it (results.json,
clogs/clog_0001.csv), all through readers.py. Every figure uses style.py.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import missing_dependency

if __name__ == "__main__" and (why := missing_dependency()):  # exit 2 with the fix, not a traceback
    print(why, file=sys.stderr)
    sys.exit(2)

import numpy as np  # noqa: E402

from . import readers, style  # noqa: E402

MIX_COLORS = {0.0: style.SPECIES_COLORS[0], 0.5: style.SPECIES_COLORS[1]}


def tail_curve(survival_size: np.ndarray, survival_p: np.ndarray, s0: float, scale: float, s_max: float,
               points: int = 60) -> tuple[np.ndarray, np.ndarray]:
    """The fitted geometric tail as a survival curve P(S >= s) = P(S >= s0) exp(-(s - s0)/s_tail)
    from s0 to s_max: measure/avalanche_stats' s_tail (not refitted here), anchored at the
    survival function's value at s0 (s0 is one of the sizes: the median)."""
    i = int(np.searchsorted(survival_size, s0))
    p0 = float(survival_p[i]) if i < len(survival_p) else 1.0
    xs = np.linspace(s0, max(s0, s_max), points)
    return xs, p0 * np.exp(-(xs - s0) / scale)


def wilson_band(p: np.ndarray, n: int, z: float = 1.96) -> tuple[np.ndarray, np.ndarray]:
    """Wilson's 95 % interval of a binomial proportion p of n (P(S >= s) of n avalanches):
    inside [0, 1] and not empty at p = 1, unlike p +- z sqrt(p (1 - p) / n)."""
    c = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / c
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / c
    return np.clip(mid - half, 0, 1), np.clip(mid + half, 0, 1)


def _clogging(run_dir: Path) -> tuple[dict, dict]:
    r = readers.read_results_json(run_dir / "results.json")
    return r, r.get("measurements", {}).get("clogging", {})


def survival_figure(study: dict, engine: str, xb: float):
    fig, axes = style.new_figure(width_in=style.SINGLE_COLUMN_IN * 1.5, height_in=3.4)
    ax = axes[0, 0]
    rows = [r for r in study["rows"] if r["engine"] == engine and r["big_mass_fraction"] == xb]
    import matplotlib

    cmap = matplotlib.colormaps[style.SPEED_CMAP]
    drawn = 0
    for k, row in enumerate(sorted(rows, key=lambda r: r["d_over_dm"])):
        _, m = _clogging(Path(row["_root"]) / row["name"])
        sv = m.get("extra", {}).get("survival")
        if not sv:  # from the sizes: P(S >= s) at each distinct size
            sizes = np.sort(np.array(m.get("extra", {}).get("avalanche_sizes", []), float))
            u = np.unique(sizes)
            sv = {"size": list(u), "probability": [float(np.mean(sizes >= x)) for x in u]}
        if len(sv["size"]) < 2:
            continue
        c = cmap(k / max(1, len(rows) - 1))
        s, p = np.array(sv["size"], float), np.array(sv["probability"], float)
        # P(S >= s) at the distinct sizes s_k holds on (s_{k-1}, s_k]: a step drawn before each point.
        ax.step(s, p, where="pre", color=c, label=f"D/d = {row['d_over_dm']:g} (n = {int(row['avalanches'])})")
        v = m.get("values", {})
        if v.get("tail_scale") and v.get("tail_start") is not None:
            ax.plot(*tail_curve(s, p, v["tail_start"], v["tail_scale"], s.max(), 50), color=c, ls="--", lw=1)
        drawn += 1
    if not drawn:
        return None
    ax.set_yscale("log")
    ax.set_xlabel("avalanche size s (grains)")
    ax.set_ylabel("P(S >= s)")
    ax.set_title(f"{style.engine_title(engine)}, X_B = {xb:g}")
    ax.legend(fontsize=8, title="dashed: exponential tail", title_fontsize=8)
    return fig


def mean_size_figure(study: dict):
    fig, axes = style.new_figure(width_in=style.SINGLE_COLUMN_IN * 1.6, height_in=3.6)
    ax = axes[0, 0]
    groups: dict = {}
    for r in study["rows"]:
        if r["mean_size"] is not None and r["avalanches"] >= 2:
            groups.setdefault((r["engine"], r["big_mass_fraction"]), []).append(r)
    if not groups:
        return None
    fits = {(f["engine"], f["big_mass_fraction"]): f for f in study.get("fits", [])}
    for (engine, xb), rows in sorted(groups.items()):
        rows.sort(key=lambda r: r["d_over_dm"])
        R = np.array([r["d_over_dm"] for r in rows])
        s = np.array([r["mean_size"] for r in rows])
        lo = np.array([r["mean_size_ci"][0] for r in rows])
        hi = np.array([r["mean_size_ci"][1] for r in rows])
        c = MIX_COLORS.get(xb, style.MUTED_COLOR)
        ax.errorbar(R, s, yerr=[s - lo, hi - s], fmt=style.ENGINE_MARKERS.get(engine, "o"), color=c,
                    mfc="white" if engine == "box2d" else c, capsize=3,
                    label=f"{style.engine_name(engine)}, X_B = {xb:g}")
        f = fits.get((engine, xb), {})
        xs = np.linspace(R.min(), R.max(), 100)
        if "exponential" in f:
            e = f["exponential"]
            ax.plot(xs, e["b"] * np.exp(e["a"] * xs**2), color=c, ls=":" if engine == "box2d" else "--", lw=1)
        if "power_law" in f and not f["power_law"].get("r_c_at_bound"):
            p = f["power_law"]
            xp = xs[xs < p["r_c"]]
            ax.plot(xp, p["a"] * (p["r_c"] - xp) ** (-p["gamma"]), color=c, ls="-", lw=0.8, alpha=0.7)
    ax.set_yscale("log")
    ax.set_ylim(bottom=1.0)  # no avalanche is smaller than one grain (intervals are cut there)
    ax.set_xlabel("outlet size D/d (d: mass-mean diameter)")
    ax.set_ylabel("mean avalanche size <s> (grains)")
    ax.set_title("dashed/dotted: B exp(a R^2); thin: A (R_c - R)^-gamma", fontsize=9)
    ax.legend(fontsize=8)
    return fig


def arch_figure(row: dict):
    run = Path(row["_root"]) / row["name"]
    csv = run / "clogs" / "clog_0001.csv"
    if not csv.exists():
        return None
    r, m = _clogging(run)
    arches = m.get("extra", {}).get("arches", [])
    if not arches:
        return None
    h = readers.read_hopper(r["scene"]["resolved_toml"], str(run))
    snap = readers.read_snapshot(csv)
    on = np.isin(snap.id, arches[0]["grain_ids"])
    fig, axes = style.new_figure(width_in=style.SINGLE_COLUMN_IN * 1.4, height_in=3.4)
    ax = axes[0, 0]
    colors = np.array(style.SPECIES_COLORS)[np.clip(snap.species, 0, 1)]
    style.grain_disks(ax, snap.x_m, snap.y_m, snap.radius_m, facecolors=colors, edgecolor="white", lw=0.3)
    style.grain_disks(ax, snap.x_m[on], snap.y_m[on], snap.radius_m[on], facecolors="none",
                      edgecolor=style.ARCH_COLOR, lw=2.0, zorder=5)
    style.draw_hopper(ax, h, key_area=False)
    W, Hb, D = h.width_m * style.MM, h.baffle_height_m * style.MM, h.outlet_m * style.MM
    half = max(3 * D, 12.0)
    ax.set_xlim(W / 2 - half, W / 2 + half)
    ax.set_ylim(Hb - 0.4 * half, Hb + 1.1 * half)
    ax.set_aspect("equal")
    ax.set_xlabel(style.LABELS["x"])
    ax.set_ylabel(style.LABELS["y"])
    ax.set_title(f"{row['name']}: arch of {int(on.sum())} grains at t = {arches[0]['t_s']:.2f} s", fontsize=9)
    return fig


def read_studies(roots: list[str]) -> dict:
    """Merges STUDY/clogging_study.json of every root (readers.read_clogging_study)."""
    study: dict = {"rows": [], "fits": []}
    for root in roots:
        part = readers.read_clogging_study(root)
        study["rows"] += part["rows"]
        study["fits"] += part["fits"]
    return study


def draw(roots: list[str], out: str | None, dpi: int) -> int:
    """`hopper plot STUDY...`: every figure prepared first, then written atomically."""
    study = read_studies(roots)
    import matplotlib

    matplotlib.use("Agg")
    dest = Path(out) if out else Path(roots[0]) / "figures"
    if dest.exists() and not dest.is_dir():
        raise readers.PlotInputError(f"--out: {dest} exists and is not a directory")
    figs = {"mean_size": mean_size_figure(study)}
    for engine, xb in sorted({(r["engine"], r["big_mass_fraction"]) for r in study["rows"]}):
        figs[f"survival_{engine}_xb{xb:g}"] = survival_figure(study, engine, xb)
        rows = sorted((r for r in study["rows"] if r["engine"] == engine and r["big_mass_fraction"] == xb),
                      key=lambda r: r["d_over_dm"])
        if rows:
            figs[f"arch_{rows[0]['name']}"] = arch_figure(rows[0])
    dest.mkdir(parents=True, exist_ok=True)
    for name, fig in figs.items():
        if fig is None:
            print(f"skipped {name}.png: no data")
            continue
        w, h = style.save_figure(fig, dest / f"{name}.png", dpi)
        print(f"wrote {dest / name}.png ({w} x {h} px)")
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m hopperplot.clog_figures", description=__doc__.split("\n")[0])
    p.add_argument("study", nargs="+", help="study folders (clogging_study.json)")
    p.add_argument("--out", help="figure folder (default: the first STUDY/figures)")
    p.add_argument("--dpi", type=int, default=150)
    a = p.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        return draw(a.study, a.out, a.dpi)
    except readers.PlotInputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
