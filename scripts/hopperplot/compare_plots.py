"""The overlay plots of `hopper compare --report DIR` (issue 10).

Usage (run by `hopper compare`, which writes the plan):
    PYTHONPATH=scripts python3 -m hopperplot.compare_plots DIR/compare_plots.json

The plan (compare/report.cpp, write_plot_plan) says what to draw and which PNG to write
into its "out_dir":
- "profiles": [{name, row, x_name, x_unit, unit, x, a: {mean, stderr}, b: {...}, test, png}]:
  A and B on the same axes with their error bars, and below them A - B with the combined
  error band;
- "fields": [{name, row, nx, ny, x0_mm, y0_mm, cell_mm, file, test, png}]: `file` (in
  out_dir) holds three float64 arrays A, B, A - B of ny * nx cells, row-major, iy = 0 at
  the bottom; drawn as three maps, A and B on one colour scale, the difference on a
  diverging one centred on zero;
- "sizes": [{name, row, a, b, test, png}]: avalanche-size histograms and survival functions;
- "series": [{name, row, unit, t_a, a, t_b, b, png, estimate?}]: both series against the
  time since their measured window began (drawn, not judged), with the block-averaged
  means +- their errors as dashed lines and bands when an estimate of the same name exists.
A and B take the two colours below in every plot; everything else is style.py's. Each PNG
is written beside its name and renamed. A bad plan exits 2 with one line naming it.
"""
from __future__ import annotations

import sys
from pathlib import Path

from . import missing_dependency

if __name__ == "__main__" and (why := missing_dependency()):  # exit 2 with the fix, not a traceback
    print(why, file=sys.stderr)
    sys.exit(2)

import numpy as np  # noqa: E402

from . import readers, style  # noqa: E402
from .readers import PlotInputError  # noqa: E402

# A and B: style.SIDE_COLORS (blue and vermillion, distinct from the species orange); the
# difference map: style.DIFF_CMAP, white at zero.
SIDE_COLORS = style.SIDE_COLORS
DIFF_CMAP = style.DIFF_CMAP
DPI = 120

# Axis labels of the quantities style.LABELS spells; other metrics use "key (unit)".
_LABEL_BY_KEY = {"flow_rate": "flow_rate", "packing_fraction": "packing", "vy_m_s": "vy", "force_mS_gstar": "force"}


def quantity_label(name: str, unit: str) -> str:
    key = name.split(".")[-1]
    if key in _LABEL_BY_KEY and _LABEL_BY_KEY[key] in style.LABELS:
        return style.LABELS[_LABEL_BY_KEY[key]]
    key = key.replace("_", " ")
    return f"{key} ({unit})" if unit and unit != "-" else key


def side_labels(plan: dict) -> tuple[str, str]:
    def one(tag: str, label: str, engine: str) -> str:
        return f"{tag}: {style.engine_title(engine)}, {Path(label).name or label}" if engine else f"{tag}: {label}"

    return one("A", plan.get("label_a", "A"), plan.get("engine_a", "")), one("B", plan.get("label_b", "B"),
                                                                              plan.get("engine_b", ""))


def title_of(item: dict) -> str:
    return f"{item['row']}: {item['name']}" if item.get("row") else item["name"]


def heading(item: dict, width: int = 60) -> str:
    """The metric's name over its test result, wrapped to the figure."""
    import textwrap

    test = item.get("test") or (item.get("estimate") or {}).get("test", "")
    lines = [title_of(item)] + (textwrap.wrap(test, width) if test else [])
    return "\n".join(lines)


def short_label(label: str) -> str:
    """"A: DEM (Hertz-Mindlin), run" -> "A: DEM (Hertz-Mindlin)" for panel titles."""
    return label.split(",")[0]


def arr(values) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def save(fig, path: Path) -> None:
    style.save_figure(fig, path, DPI)


def draw_profile(item: dict, labels: tuple[str, str], out: Path) -> None:
    x = arr(item["x"])
    a, ea = arr(item["a"]["mean"]), arr(item["a"]["stderr"])
    b, eb = arr(item["b"]["mean"]), arr(item["b"]["stderr"])
    fig, axes = _two_panels()
    top, bottom = axes[0, 0], axes[1, 0]
    for k, (y, e) in enumerate(((a, ea), (b, eb))):
        top.errorbar(x, y, yerr=np.where(np.isfinite(e), e, 0), color=SIDE_COLORS[k], marker="o", ms=3.5,
                     capsize=2, lw=1.2, label=labels[k])
    top.set_ylabel(quantity_label(item["name"], item.get("unit", "")))
    top.legend(loc="best", frameon=False)
    top.set_title(heading(item), fontsize=style.FONT_SIZE - 1)
    d = a - b
    band = np.sqrt(np.nan_to_num(ea) ** 2 + np.nan_to_num(eb) ** 2)
    bottom.axhline(0, color="0.5", lw=0.8)
    bottom.fill_between(x, -band, band, color="0.85", label="combined error")
    bottom.plot(x, d, color="black", marker="o", ms=3, lw=1.0, label="A - B")
    bottom.set_ylabel("A - B")
    xl = item.get("x_name", "x")
    bottom.set_xlabel(f"{xl} ({item['x_unit']})" if item.get("x_unit") else xl)
    bottom.legend(loc="best", frameon=False, fontsize=style.FONT_SIZE - 2)
    save(fig, out / item["png"])


def _two_panels():
    """A tall panel for A and B over a short one for A - B, sharing x (style.new_figure
    has no height ratios)."""
    import matplotlib.pyplot as plt

    style.apply_style()
    return plt.subplots(2, 1, figsize=(style.SINGLE_COLUMN_IN * 1.7, 5.0), sharex=True, squeeze=False,
                        layout="constrained", gridspec_kw={"height_ratios": [2.2, 1]})


def draw_field(item: dict, labels: tuple[str, str], out: Path) -> None:
    nx, ny = int(item["nx"]), int(item["ny"])
    a, b, d = readers.read_compare_field(out / item["file"], nx, ny)
    x0, y0, cell = float(item["x0_mm"]), float(item["y0_mm"]), float(item["cell_mm"])
    extent = (x0, x0 + nx * cell, y0, y0 + ny * cell)
    # Three panels of the grid's aspect, about 1.5 in wide beside their colour bars, plus the titles.
    panel_h = min(max(1.5 * ny / nx, 1.4), 6.0)
    fig, axes = style.new_figure(1, 3, width_in=style.DOUBLE_COLUMN_IN, height_in=panel_h + 1.6)
    finite = np.concatenate([a[np.isfinite(a)], b[np.isfinite(b)]])
    vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if vmin == vmax:
        vmax = vmin + 1e-12
    for k, grid in enumerate((a, b)):
        ax = axes[0, k]
        im = ax.imshow(grid, origin="lower", extent=extent, vmin=vmin, vmax=vmax, interpolation="nearest")
        ax.set_title(short_label(labels[k]), fontsize=style.FONT_SIZE - 2)
    fig.colorbar(im, ax=axes[0, 1], shrink=0.9, label=quantity_label(item["name"], ""))
    lim = float(np.nanmax(np.abs(d))) if np.isfinite(d).any() else 0.0
    lim = lim if lim > 0 else 1e-12
    im = axes[0, 2].imshow(d, origin="lower", extent=extent, cmap=DIFF_CMAP, vmin=-lim, vmax=lim,
                           interpolation="nearest")
    axes[0, 2].set_title("A - B", fontsize=style.FONT_SIZE - 2)
    fig.colorbar(im, ax=axes[0, 2], shrink=0.9, label="A - B")
    for ax in axes[0]:
        ax.set_xlabel(style.LABELS["x"])
        ax.set_aspect("equal")
    axes[0, 0].set_ylabel(style.LABELS["y"])
    fig.suptitle(heading(item, 90), fontsize=style.FONT_SIZE - 1)
    save(fig, out / item["png"])


def draw_sizes(item: dict, labels: tuple[str, str], out: Path) -> None:
    a, b = arr(item["a"]), arr(item["b"])
    fig, axes = style.new_figure(1, 2, width_in=style.DOUBLE_COLUMN_IN, height_in=3.4)
    top = max(a.max() if a.size else 0, b.max() if b.size else 0)
    bins = np.linspace(0, top + 1, min(40, int(top) + 2))
    for k, s in enumerate((a, b)):
        if not s.size:
            continue
        axes[0, 0].hist(s, bins=bins, histtype="step", density=True, color=SIDE_COLORS[k], lw=1.5,
                        label=f"{short_label(labels[k])}: n = {s.size}, mean {s.mean():.3g}")
        v = np.sort(s)
        surv = 1.0 - np.arange(v.size) / v.size  # P(S >= v_i)
        axes[0, 1].step(v, surv, where="post", color=SIDE_COLORS[k], lw=1.5)
    axes[0, 0].set_xlabel("avalanche size s (grains)")
    axes[0, 0].set_ylabel("probability density")
    axes[0, 1].legend(*axes[0, 0].get_legend_handles_labels(), loc="upper right", frameon=False,
                      fontsize=style.FONT_SIZE - 3)
    axes[0, 1].set_yscale("log")
    axes[0, 1].set_xlabel("avalanche size s (grains)")
    axes[0, 1].set_ylabel("P(S >= s)")
    fig.suptitle(heading(item, 90), fontsize=style.FONT_SIZE - 1)
    save(fig, out / item["png"])


def window_time(t: np.ndarray) -> np.ndarray:
    """Time since the measured window began: the first sample ends one interval in."""
    if t.size == 0:
        return t
    dt = t[1] - t[0] if t.size > 1 else 0.0
    return t - (t[0] - dt)


def draw_series(item: dict, labels: tuple[str, str], out: Path) -> None:
    fig, axes = style.new_figure(1, 1, width_in=style.SINGLE_COLUMN_IN * 1.9)
    ax = axes[0, 0]
    for k, (t, v) in enumerate(((arr(item["t_a"]), arr(item["a"])), (arr(item["t_b"]), arr(item["b"])))):
        n = min(t.size, v.size)
        if n == 0:
            continue
        t, v = window_time(t[:n]), v[:n]
        ax.plot(t, v, color=SIDE_COLORS[k], lw=1.0, alpha=0.85,
                label=f"{labels[k]} (mean {np.nanmean(v):.4g})")
    est = item.get("estimate")
    if est:  # the block-averaged means with their standard errors
        for k, side in enumerate(("a", "b")):
            m, e = est.get(side), est.get("err_" + side)
            if m is None:
                continue
            ax.axhline(m, color=SIDE_COLORS[k], lw=1.6, ls="--")
            if e is not None:
                ax.axhspan(m - e, m + e, color=SIDE_COLORS[k], alpha=0.15, lw=0)
    ax.set_xlabel("time since the measured window began (s)")
    ax.set_ylabel(quantity_label(item["name"], item.get("unit", "")))
    if item["name"].endswith("kinetic_energy"):
        ax.set_yscale("log")
    ax.set_title(heading(item), fontsize=style.FONT_SIZE - 1)
    ax.legend(loc="best", frameon=False, fontsize=style.FONT_SIZE - 2)
    save(fig, out / item["png"])


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    try:
        if len(args) != 1:
            raise PlotInputError("usage: python3 -m hopperplot.compare_plots PLAN.json")
        plan = readers.read_compare_plan(Path(args[0]))
        out = Path(plan["out_dir"])
        labels = side_labels(plan)
        drawn = 0
        for key, draw in (("profiles", draw_profile), ("fields", draw_field), ("sizes", draw_sizes),
                          ("series", draw_series)):
            for item in plan.get(key, []):
                try:
                    draw(item, labels, out)
                except (KeyError, TypeError, ValueError) as e:
                    raise PlotInputError(f"{args[0]}: {key} item {item.get('name', '?')!r}: {e!r}") from None
                drawn += 1
    except PlotInputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"compare_plots: {drawn} plot{'s' if drawn != 1 else ''} in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
