"""Figures and movies of hopper runs (Debian's python3-matplotlib and python3-numpy).

- `readers`: every file the figures read (results, fields, snapshots, sweep tables,
  Beverloo fits, clogging studies, compare verdicts and plot plans, trade-off tables).
- `style`: the one figure style of the project: palette, engine names, labels, drawing.
- `plot`: `python3 -m hopperplot.plot RESULTS... [--out DIR]` (also `hopper plot`): the
  figures of one run (`figures`), of a sweep (`sweep_figures`) or of a clogging study
  (`clog_figures`), one PNG each.
- `movie`: `python3 -m hopperplot.movie RUN_DIR [RUN_DIR2]` (also `hopper movie`).
- `compare_plots`: the overlays of `hopper compare --report`; `tradeoff_figure`: the
  plot of `hopper tradeoff`.

Importing the package never exits: each tool's entry point (`python3 -m hopperplot.X`)
calls `missing_dependency()` first and exits 2 with its fix instead of a traceback.
"""
from __future__ import annotations

import importlib.util
import sys


def missing_dependency() -> str | None:
    """The error line to print when matplotlib or numpy cannot be imported, else None."""
    for name in ("numpy", "matplotlib"):
        if importlib.util.find_spec(name) is None:
            return (f"error: {sys.executable} cannot import {name}; run `bash scripts/setup.sh` "
                    "(installs python3-matplotlib, python3-numpy, ffmpeg)")
    return None
