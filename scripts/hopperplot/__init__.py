"""Figures and movies of hopper runs (Debian's python3-matplotlib and python3-numpy).

- `style`: the one figure style of the project, colour maps, and readers for a run
  directory (results.json, snapshots) and the hopper geometry of its resolved scene.
- `movie`: `python3 -m hopperplot.movie RUN_DIR [RUN_DIR2]` (also `hopper movie`).
- `plot`: `python3 -m hopperplot.plot RESULTS... [--out DIR]` (also `hopper plot`): the
  figures of one run (`figures`) or of a sweep (`sweep_figures`), one PNG each.

Importing the package checks for matplotlib and numpy once, so every tool (and `hopper
movie`, `hopper plot`, which run them) exits 2 with the fix instead of a traceback.
"""
import sys

try:
    import matplotlib  # noqa: F401
    import numpy  # noqa: F401
except ImportError as e:
    print(f"error: {sys.executable} cannot import {e.name}; run `bash scripts/setup.sh` "
          "(installs python3-matplotlib, python3-numpy, ffmpeg)", file=sys.stderr)
    raise SystemExit(2) from None
