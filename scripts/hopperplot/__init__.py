"""Figures and movies of hopper runs (Debian's python3-matplotlib and python3-numpy).

- `style`: the one figure style of the project, colour maps, and readers for a run
  directory (results.json, snapshots) and the hopper geometry of its resolved scene.
- `movie`: `python3 -m hopperplot.movie RUN_DIR [RUN_DIR2]` (also `hopper movie`).
"""
