"""The figures a set of results supports, one PNG each (issue 8).

Usage (also `hopper plot ...`):
    PYTHONPATH=scripts python3 -m hopperplot.plot RESULTS... [--out DIR] [--only NAME]
        [--dpi N] [--force-levels 10,35,50] [--speed-levels 0.015,0.03,0.045,0.06] [--map-top-mm Y]

RESULTS: results.json files, run directories, or sweep folders (a table.json of `hopper
sweep`: its finished runs, paths resolved by readers.read_sweep_table). One run: its figures (figures.py:
fig2_force_map, snapshot_species, fig5_packing_map, fig5_velocity_map,
fig7_key_area_profiles, fig8_columns, flow_series; a clog run's avalanche_sizes and
avalanche_survival; pile_psi6, the settled pile by |psi_6|, when the folder has its pile;
fig_psi6_map with measure.structure = true) into the run directory (default). A fill
folder (`hopper fill --out DIR`: fill.json and pile.bin): pile_psi6; several fill folders:
fill_figures.py's fills_structure (packing, psi_6, crystalline fraction per protocol).
Several: the sweep figures (sweep_figures.py: sweep_Q_vs_D, sweep_Q_vs_XB,
sweep_key_area_vs_XB, sweep_Hc_vs_XB; map_panels.py: maps_velocity and maps_force, the
runs' Fig. 5 speed and Fig. 2 force maps side by side on one colour scale, for at most 6 runs
with fields) into ./plots (default). Clogging study folders
(`hopper clog-study` output, clogging_study.json): clog_figures.py (mean_size,
survival_<engine>_xb<X_B>, arch_<run>) into the first STUDY/figures (default).

A figure the results cannot support is skipped with one line saying why; `--only NAME`
(repeatable or comma-separated) draws only those and refuses one it cannot draw. Every
figure is prepared (its data read and checked) before any is drawn, and each PNG is
written beside its final name and renamed: bad input exits 2 with one line naming the
file and what is wrong, and writes nothing.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import missing_dependency

if __name__ == "__main__" and (why := missing_dependency()):  # exit 2 with the fix, not a traceback
    print(why, file=sys.stderr)
    sys.exit(2)

from . import clog_figures, readers, style  # noqa: E402
from .figures import FILL_FIGURES, RUN_FIGURES, Options, Skip  # noqa: E402
from .readers import PlotInputError  # noqa: E402
from .fill_figures import FILLS_FIGURES  # noqa: E402
from .map_panels import MAP_PANEL_FIGURES  # noqa: E402
from .sweep_figures import SWEEP_FIGURES as _SWEEP_ONLY, pool_replicas, to_point  # noqa: E402

# Several runs: the sweep plots, and the maps side by side (map_panels.py).
SWEEP_FIGURES = {**_SWEEP_ONLY, **MAP_PANEL_FIGURES}

DPI_RANGE = (20, 600)


def _levels(flag: str, text: str) -> tuple[float, ...]:
    try:
        v = tuple(float(s) for s in text.split(",") if s.strip())
    except ValueError:
        raise PlotInputError(f"{flag}: '{text}' is not a comma-separated list of numbers") from None
    if not v or any(not x > 0 for x in v):
        raise PlotInputError(f"{flag}: '{text}': give one or more positive numbers")
    return v


def parse_args(argv: list[str]) -> tuple[argparse.Namespace, Options]:
    p = argparse.ArgumentParser(prog="hopper plot", description=__doc__.split("\n")[0])
    p.add_argument("results", nargs="+", metavar="RESULTS", help="results.json files, run directories or sweep folders")
    p.add_argument("--out", help="output folder (default: the run directory for one run, ./plots for several)")
    p.add_argument("--only", action="append", default=[], metavar="NAME", help="draw only these figures")
    p.add_argument("--dpi", default="150", help="dots per inch (default 150)")
    p.add_argument("--force-levels", default="10,35,50", help="force contour levels, m_S g* (default 10,35,50)")
    p.add_argument("--speed-levels", default="0.015,0.03,0.045,0.06", help="speed contour levels, m/s (default: the paper's Fig. 5 labels 0.015,0.03,0.045,0.06)")
    p.add_argument("--map-top-mm", default=None, help="top of the maps, mm (default Hb + 1.2 W)")
    a = p.parse_args(argv)
    try:
        dpi = int(a.dpi)
    except ValueError:
        raise PlotInputError(f"--dpi: '{a.dpi}' is not an integer") from None
    if not DPI_RANGE[0] <= dpi <= DPI_RANGE[1]:
        raise PlotInputError(f"--dpi: {dpi} is outside [{DPI_RANGE[0]}, {DPI_RANGE[1]}]")
    top = None
    if a.map_top_mm is not None:
        try:
            top = float(a.map_top_mm)
        except ValueError:
            raise PlotInputError(f"--map-top-mm: '{a.map_top_mm}' is not a number") from None
    opt = Options(dpi=dpi, force_levels=_levels("--force-levels", a.force_levels),
                  speed_levels=_levels("--speed-levels", a.speed_levels), map_top_mm=top)
    a.only = [n.strip().removesuffix(".png") for s in a.only for n in s.split(",") if n.strip()]
    return a, opt


def select(only: list[str], n_runs: int, fill: bool = False) -> dict:
    table = (FILL_FIGURES if fill else RUN_FIGURES) if n_runs == 1 else SWEEP_FIGURES
    for name in only:
        if name in table:
            continue
        if fill and name in RUN_FIGURES:
            raise PlotInputError(f"--only {name}: a fill folder has a pile only ({', '.join(FILL_FIGURES)})")
        if name in RUN_FIGURES or name in SWEEP_FIGURES:
            need = "one run" if name in RUN_FIGURES else "several runs (a sweep)"
            raise PlotInputError(f"--only {name}: needs {need}, got {n_runs} results")
        raise PlotInputError(f"--only {name}: no such figure (one run: {', '.join(RUN_FIGURES)}; "
                             f"several: {', '.join(SWEEP_FIGURES)})")
    return {k: v for k, v in table.items() if not only or k in only}


def out_dir(out: str | None, rfs: list[readers.ResultsFile]) -> Path:
    d = Path(out) if out is not None else (rfs[0].dir if len(rfs) == 1 else Path("plots"))
    if d.exists() and not d.is_dir():
        raise PlotInputError(f"--out: {d} exists and is not a directory")
    return d


def expand(results: list[str], rows: dict | None = None) -> list[str]:
    """A sweep folder (its table.json) stands for its finished runs, in the table's order;
    `rows` (if given) gets each such run's table row, by its resolved results.json path (the
    replicas' pooled values, sweep_figures.pool_replicas)."""
    out = []
    for r in results:
        if (Path(r) / "table.json").is_file() and not (Path(r) / "results.json").exists():
            t = readers.read_sweep_table(r)
            for row in t.rows:
                if row.get("ok"):
                    out.append(str(row["results"]))
                    if rows is not None:
                        rows[str(Path(row["results"]).resolve())] = row
        else:
            out.append(r)
    return out


def main(argv: list[str] | None = None) -> int:
    try:
        a, opt = parse_args(sys.argv[1:] if argv is None else argv)
        studies = [r for r in a.results if (Path(r) / "clogging_study.json").is_file()]
        if studies:  # clogging studies (hopper clog-study): their own figures (clog_figures.py)
            if len(studies) != len(a.results) or a.only:
                raise PlotInputError("clogging study folders (clogging_study.json) are drawn on their own: "
                                     "give only study folders, without --only")
            return clog_figures.draw(studies, a.out, opt.dpi)
        table_rows: dict = {}
        rfs = [readers.read_results(r) for r in expand(a.results, table_rows)]
        fills = sum(rf.is_fill for rf in rfs)
        if len(rfs) > 1 and 0 < fills < len(rfs):
            raise PlotInputError(f"{next(rf.path for rf in rfs if rf.is_fill)}: fill folders are drawn without runs "
                                 "(give only fill folders, or only runs)")
        figures = FILLS_FIGURES if len(rfs) > 1 and fills else select(a.only, len(rfs), len(rfs) == 1 and rfs[0].is_fill)
        if figures is FILLS_FIGURES:
            for name in a.only:
                if name not in FILLS_FIGURES:
                    raise PlotInputError(f"--only {name}: several fill folders draw {', '.join(FILLS_FIGURES)}")
        dest = out_dir(a.out, rfs)
        cache: dict = {}
        if len(rfs) > 1 and not fills:
            cache["points"] = pool_replicas([to_point(rf) for rf in rfs], table_rows)
        target = rfs[0] if len(rfs) == 1 else rfs
        prepared, skipped = {}, []
        for name, (prepare, _) in figures.items():
            try:
                prepared[name] = prepare(target, opt, cache)
            except Skip as e:
                if name in a.only:
                    raise PlotInputError(f"--only {name}: cannot draw it: {e}") from None
                skipped.append((name, str(e)))
    except PlotInputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    if prepared:
        dest.mkdir(parents=True, exist_ok=True)
    for name, data in prepared.items():
        fig = figures[name][1](data, opt)
        w, h = style.save_figure(fig, dest / f"{name}.png", opt.dpi)
        print(f"wrote {dest / name}.png ({w} x {h} px)")
    for name, why in skipped:
        print(f"skipped {name}.png: {why}")
    if len(rfs) > 1 and not a.only and not fills:
        print(f"note: {len(rfs)} results: sweep figures only (give one run for its own figures)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
