"""The one figure style of the project: every figure (run and sweep figures, clogging
study, comparison overlays, movies, the trade-off plot) draws through this module, so a
grain, a wall, a unit, a colour or an engine's name means the same thing everywhere.

- `apply_style()` sets matplotlib's rcParams (fonts legible at a glance on a slide or a
  README: 11 pt text, 12 pt titles); `new_figure()` makes a figure in that style;
  `save_figure()` writes a PNG atomically (beside its name, then renamed).
- Colours: `PALETTE`, the one qualitative palette (Okabe-Ito, safe for colour-blind
  readers), and the named uses of it: `SPECIES_COLORS` (small blue, big orange),
  `SIDE_COLORS` (A and B of a comparison), `HIGHLIGHT_COLOR` (arches, the Pareto front);
  colour maps `SPEED_CMAP`, `FORCE_CMAP`, `PACKING_CMAP`, `DIFF_CMAP`, `ORDER_CMAP`.
- `ENGINES`: the one engine-name table (`engine_name()` short, `engine_title()` long) and
  `ENGINE_MARKERS`.
- `LABELS`: axis labels with their units, one spelling for each quantity.
- `draw_hopper()`, `grain_disks()`, `set_hopper_view()`: walls, baffles, key area and
  grains drawn to scale in millimetres.

Files are read in `readers.py` (numpy only); matplotlib's heavier modules load in the
drawing functions, so a tool refuses bad input fast.
"""
from __future__ import annotations

import os
from pathlib import Path

import matplotlib
import numpy as np

from .readers import MM, Hopper

# --- style ---------------------------------------------------------------------------
FONT_SIZE = 11
RC_PARAMS = {
    "font.size": FONT_SIZE,
    "axes.titlesize": FONT_SIZE + 1,
    "axes.labelsize": FONT_SIZE,
    "xtick.labelsize": FONT_SIZE - 1,
    "ytick.labelsize": FONT_SIZE - 1,
    "legend.fontsize": FONT_SIZE - 1,
    "figure.titlesize": FONT_SIZE + 2,
    "axes.linewidth": 0.8,
    "axes.grid": False,
    "lines.linewidth": 1.5,
    "figure.facecolor": "white",
    "savefig.facecolor": "white",
    "savefig.bbox": None,  # movies need every frame the same size
    "image.cmap": "viridis",
}
SINGLE_COLUMN_IN = 3.4  # a journal column; figures.py sizes figures from these
DOUBLE_COLUMN_IN = 7.0

# Okabe-Ito: black, orange, sky blue, bluish green, yellow, blue, vermillion, reddish purple.
OKABE_ITO = {"black": "#000000", "orange": "#E69F00", "sky": "#56B4E9", "green": "#009E73", "yellow": "#F0E442",
             "blue": "#0072B2", "vermillion": "#D55E00", "purple": "#CC79A7"}
# The order series take their colours in (groups of a sweep, columns A..E, contour levels).
PALETTE = tuple(OKABE_ITO[c] for c in ("blue", "orange", "green", "purple", "vermillion", "sky", "black", "yellow"))

SPECIES_NAMES = ("small", "big")
SPECIES_COLORS = (OKABE_ITO["blue"], OKABE_ITO["orange"])
SIDE_COLORS = (OKABE_ITO["blue"], OKABE_ITO["vermillion"])  # A and B of `hopper compare`
HIGHLIGHT_COLOR = "#D62728"  # clogging arches, the Pareto front: red over any grain colour
ARCH_COLOR = HIGHLIGHT_COLOR
SPEED_CMAP = "viridis"
FORCE_CMAP = "magma_r"
PACKING_CMAP = "cividis"  # perceptually even: loose (dark) to dense (bright)
DIFF_CMAP = "RdBu_r"  # differences: white at zero
ORDER_CMAP = "plasma"  # |psi_6|, 0 (disordered, dark) to 1 (hexagonal, bright); sequential
STREAM_COLOR = "white"
NAN_COLOR = "#d9d9d9"  # grid cells no grain visited
WALL_COLOR = "black"
KEY_AREA_COLOR = "black"
MUTED_COLOR = "0.4"  # reference lines, proxy legend marks

# The engines: short name (legends, tables) and title (panel titles).
ENGINES = {"dem": ("DEM", "DEM (Hertz-Mindlin)"), "box2d": ("Box2D", "Box2D (rigid bodies)")}
ENGINE_MARKERS = {"dem": "o", "box2d": "s"}

LABELS = {
    "x": "x (mm)",
    "y": "y (mm)",
    "t": "t (s)",
    "t_open": "time since the outlet opened (s)",
    "speed": "speed |v| (m/s)",
    "vy": "$v_y$ (m/s)",
    "force": "contact force $f_\\Sigma\\,/\\,(m_S\\,g^*)$",
    "flow_rate": "outlet flow rate ($m_S$/s)",
    "packing": "packing fraction $\\phi$",
    "psi6": "|psi_6| (bond-orientational order)",
    "theta": "$\\theta$ (rad)",
    "theta_deg": "$\\theta$ (deg)",
    "vn": "normal velocity $v_n$ (m/s)",
    "vn_mean": "key-area $\\bar v_n$ (m/s)",
    "phi_key": "key-area packing fraction $\\phi$",
    "q_sector": "sector flow rate $q$ ($m_S$/s)",
    "Q": "flow rate $Q$ ($m_S$/s)",
    "D": "outlet width $D$ (mm)",
    "XB": "mass fraction of big grains $X_B$",
    "height": "height above the baffles (mm)",
    "Hc": "critical height $H_c$ (mm)",
}


def apply_style() -> None:
    """Sets the project's rcParams (idempotent)."""
    matplotlib.rcParams.update(RC_PARAMS)


def new_figure(nrows: int = 1, ncols: int = 1, width_in: float = DOUBLE_COLUMN_IN, height_in: float | None = None,
               layout: str | None = "constrained", **subplot_kw):
    """A figure in the project style; returns (fig, axes) with axes always a 2-D array."""
    import matplotlib.pyplot as plt

    apply_style()
    if height_in is None:
        height_in = width_in * 0.62 * nrows / ncols
    fig, axes = plt.subplots(nrows, ncols, figsize=(width_in, height_in), squeeze=False, layout=layout,
                             subplot_kw=subplot_kw or None)
    return fig, axes


def engine_name(engine: str) -> str:
    """"DEM", "Box2D" (or the name as given for another engine)."""
    return ENGINES.get(engine, (engine, engine))[0]


def engine_title(engine: str) -> str:
    """"DEM (Hertz-Mindlin)", "Box2D (rigid bodies)"."""
    return ENGINES.get(engine, (engine, engine))[1]


def save_figure(fig, path: Path, dpi: int) -> tuple[int, int]:
    """Writes fig to path as PNG atomically (beside it, then renamed), closes it; returns its pixel size."""
    import matplotlib.pyplot as plt

    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp{os.getpid()}.png")
    try:
        fig.savefig(tmp, dpi=dpi, format="png")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    w, h = fig.get_size_inches() * dpi
    plt.close(fig)
    return round(w), round(h)


# --- drawing -------------------------------------------------------------------------
def draw_hopper(ax, h: Hopper, key_area: bool = True, wall_lw: float = 2.0) -> None:
    """Side walls, the two baffles at Hb with the outlet gap, and the key area (physics.md §6.2:
    half annulus on (W/2, Hb), inner radius D/2, width 2 d_S, upper half plane), in mm."""
    from matplotlib import patheffects
    from matplotlib.patches import Wedge

    W, H, Hb, D = h.width_m * MM, h.height_m * MM, h.baffle_height_m * MM, h.outlet_m * MM
    kw = dict(color=WALL_COLOR, lw=wall_lw, solid_capstyle="butt", zorder=3)
    ax.plot([0, 0], [0, H], **kw)
    ax.plot([W, W], [0, H], **kw)
    ax.plot([0, 0.5 * (W - D)], [Hb, Hb], **kw)
    ax.plot([0.5 * (W + D), W], [Hb, Hb], **kw)
    if key_area and D > 0:
        r_in, sigma = h.key_inner_radius_m * MM, h.key_width_m * MM
        # Black on a white halo: visible over grains of any colour map.
        ax.add_patch(Wedge((0.5 * W, Hb), r_in + sigma, 0, 180, width=sigma, fill=False, ec=KEY_AREA_COLOR,
                           lw=1.3, zorder=4, label="key area",
                           path_effects=[patheffects.withStroke(linewidth=3.0, foreground="white")]))


def set_hopper_view(ax, h: Hopper, margin_mm: float = 1.5) -> None:
    """Equal aspect, the whole hopper in view, axes labelled in mm."""
    ax.set_xlim(-margin_mm, h.width_m * MM + margin_mm)
    ax.set_ylim(-margin_mm, h.height_m * MM + margin_mm)
    ax.set_aspect("equal")
    ax.set_xlabel(LABELS["x"])
    ax.set_ylabel(LABELS["y"])


def grain_disks(ax, x_m, y_m, radius_m, facecolors=None, edgecolor="none", lw=0.0, zorder=2, **kw):
    """Grains as disks of their real radius (data units, not markers); added to ax."""
    from matplotlib.collections import EllipseCollection

    d = 2.0 * np.asarray(radius_m) * MM
    c = EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=np.column_stack([x_m, y_m]) * MM,
                          offset_transform=ax.transData, facecolors=facecolors, edgecolors=edgecolor,
                          linewidths=lw, zorder=zorder, **kw)
    ax.add_collection(c)
    return c
