"""Maps of several runs side by side, one panel per run on one colour scale (issue 18):
the paper's Fig. 5 velocity row (maps_velocity) and its Fig. 2 force row (maps_force), each
with the paper's contour levels (Options.speed_levels, Options.force_levels), for a sweep
over X_B at one outlet. Panels are ordered by D, then gamma, then X_B; at most MAX_PANELS.

One colour scale for every panel is what makes the row a comparison: a per-panel scale would
hide a faster or a more loaded mixture. The scale is the 99th percentile of every panel's
cells in the window (the speed map: those above the baffles; the force map: at least 1.15x
the highest level that is in the data).
"""
from __future__ import annotations

import numpy as np

from . import readers, style
from .figures import (FORCE_SCALAR_TEXT, Options, Skip, _contour, _label_contours, _norm_from, _window_rows,
                      force_level_colors, force_norm, map_image, map_window_mm, speed_level_colors, streamlines)
from .readers import MM

MAX_PANELS = 6
PANEL_WIDTH_IN = 3.2
PANEL_HEIGHT_IN = 5.2


def _panel_runs(rfs, array: str) -> list[tuple[readers.ResultsFile, readers.Fields]]:
    """The runs that have the array, ordered; Skip when fewer than two."""
    runs, why = [], []
    for rf in rfs:
        f, reason = readers.read_fields(rf)
        if f is None:
            why.append(reason)
            continue
        if array not in f.arrays or not np.isfinite(f.arrays[array]).any() or f.nx < 2 or f.ny < 2:
            why.append(f"{rf.path}: no usable \"{array}\" field")
            continue
        runs.append((rf, f))
    if len(runs) < 2:
        raise Skip(f"needs at least two runs with fields ({len(runs)} have them"
                   + (f"; {why[0]}" if why else "") + ")")
    if len(runs) > MAX_PANELS:
        raise Skip(f"{len(runs)} runs with fields: at most {MAX_PANELS} panels (give the runs of one outlet)")

    def order(item):
        rf = item[0]
        return (rf.hopper.outlet_m, rf.hopper.size_ratio, float(rf.scene.get("grains", {}).get("big_mass_fraction", 0)))

    return sorted(runs, key=order)


def _title(rf: readers.ResultsFile, with_gravity: bool) -> str:
    g = rf.scene.get("grains", {})
    grav = f", $g^*$ = {rf.hopper.g_star_m_s2:.3g} m/s$^2$" if with_gravity else ""
    return (f"{style.engine_name(rf.engine)}, $X_B$ = {g.get('big_mass_fraction', float('nan')):g}{grav}\n"
            f"D = {rf.hopper.outlet_m * MM:g} mm, $\\gamma$ = {rf.hopper.size_ratio:g}")


def _gravity_differs(runs) -> bool:
    """The panels' g* differ (a gravity study): each title names its own."""
    return len({round(rf.hopper.g_star_m_s2, 12) for rf, _ in runs}) > 1


def _suptitle(fig, text: str) -> None:
    """The row's title, wrapped to the figure's width (two panels are narrower than the text)."""
    import textwrap

    fig.suptitle("\n".join(textwrap.wrap(text, width=int(fig.get_figwidth() * 13))), fontsize=style.FONT_SIZE)


def _row(n: int):
    w = round(PANEL_WIDTH_IN * n + 1.0, 3)  # + the colour bar; rounded: whole pixels at any dpi of 1/1000 in
    return style.new_figure(1, n, width_in=w, height_in=PANEL_HEIGHT_IN, sharey=True)


def _all_cells(values: list[np.ndarray]) -> np.ndarray:
    """Every panel's cells as one array: one colour scale for the row."""
    return np.concatenate([a.ravel() for a in values])


def _panel(ax, rf, f, values, window, cmap_name, norm, with_gravity=False):
    im = map_image(ax, rf, f, values, window, cmap_name, norm)
    ax.set_title(_title(rf, with_gravity), fontsize=style.FONT_SIZE - 1)
    return im


# --- Fig. 5 row: speed with streamlines and the paper's labels ------------------------------
def prepare_maps_velocity(rfs, opt: Options, cache: dict) -> dict:
    runs = _panel_runs(rfs, "vy_m_s")
    return {"runs": runs, "windows": [map_window_mm(rf.hopper, f, opt.map_top_mm) for rf, f in runs]}


def draw_maps_velocity(d: dict, opt: Options):
    runs, windows = d["runs"], d["windows"]
    speeds, above = [], []
    for (rf, f), w in zip(runs, windows):
        rows = _window_rows(f, w)
        s = np.full((f.ny, f.nx), np.nan)
        s[rows] = np.hypot(f.arrays["vx_m_s"][rows], f.arrays["vy_m_s"][rows])
        speeds.append(s)
        above.append(s[f.centres_mm()[1] > rf.hopper.baffle_height_m * MM])
    # The scale from the cells above the baffles, where the paper's maps look: the jet below
    # the outlet (3x faster) would crowd the hopper's speeds into the bottom of the scale.
    norm = _norm_from(_all_cells(above), None, 99.0)
    fig, axes = _row(len(runs))
    levels = sorted(opt.speed_levels)
    colors = speed_level_colors(len(levels))
    cmap = style.SPEED_CMAP
    for k, ((rf, f), w, s) in enumerate(zip(runs, windows, speeds)):
        ax = axes[0, k]
        im = _panel(ax, rf, f, s, w, cmap, norm, _gravity_differs(runs))
        xc, yc = f.centres_mm()
        rows = _window_rows(f, w)
        streamlines(ax, xc, yc[rows], f.arrays["vx_m_s"][rows], f.arrays["vy_m_s"][rows], 0.9, 0.6)
        _label_contours(ax, _contour(ax, xc, yc, s, levels, colors, 1.4), lambda v: f"{v:g}")
    axes[0, 0].set_ylabel(style.LABELS["y"])
    cb = fig.colorbar(im, ax=list(axes[0]), extend="max", shrink=0.85, pad=0.01)
    cb.set_label(style.LABELS["speed"])
    _suptitle(fig, f"grain speed (grain-area weighted per {runs[0][1].cell_mm:g} mm cell, time-averaged); contours "
                   f"{', '.join(f'{v:g}' for v in levels)} m/s (the paper's Fig. 5 labels)")
    return fig


# --- Fig. 2 row: the contact force with the arch contours ---------------------------------
def prepare_maps_force(rfs, opt: Options, cache: dict) -> dict:
    runs = _panel_runs(rfs, "force_mS_gstar")
    scalars = {f.force_scalar for _, f in runs}
    if len(scalars) > 1:
        raise Skip(f"the runs' force maps average different scalars ({', '.join(sorted(scalars))}): "
                   "not comparable on one scale")
    return {"runs": runs, "windows": [map_window_mm(rf.hopper, f, opt.map_top_mm) for rf, f in runs]}


def draw_maps_force(d: dict, opt: Options):
    runs, windows = d["runs"], d["windows"]
    forces = []
    for (rf, f), w in zip(runs, windows):
        rows = _window_rows(f, w)
        a = np.full((f.ny, f.nx), np.nan)
        a[rows] = f.arrays["force_mS_gstar"][rows]
        forces.append(a)
    norm = force_norm(_all_cells(forces), opt.force_levels)
    fig, axes = _row(len(runs))
    levels = sorted(opt.force_levels)
    colors = force_level_colors(len(levels))
    cmap = style.FORCE_CMAP
    for k, ((rf, f), w, a) in enumerate(zip(runs, windows, forces)):
        ax = axes[0, k]
        im = _panel(ax, rf, f, a, w, cmap, norm, _gravity_differs(runs))
        xc, yc = f.centres_mm()
        _label_contours(ax, _contour(ax, xc, yc, a, levels, colors, 1.5), "%g")
    axes[0, 0].set_ylabel(style.LABELS["y"])
    title_word, cb_word = FORCE_SCALAR_TEXT.get(runs[0][1].force_scalar, ("force", "force"))
    cb = fig.colorbar(im, ax=list(axes[0]), extend="max", shrink=0.85, pad=0.01)
    cb.set_label(f"{cb_word} [$m_S\\,g^*$]")
    _suptitle(fig, f"{title_word} / $m_S\\,g^*$, time-averaged; contours {', '.join(f'{v:g}' for v in levels)} "
                   f"(the paper's Fig. 2: arch 35 and 50, flat line 10)")
    return fig


MAP_PANEL_FIGURES = {
    "maps_velocity": (prepare_maps_velocity, draw_maps_velocity),
    "maps_force": (prepare_maps_force, draw_maps_force),
}
