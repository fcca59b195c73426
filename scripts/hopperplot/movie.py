"""A movie of a hopper run's snapshots, or of two runs side by side (issue 13).

Usage (also `hopper movie ...`):
    PYTHONPATH=scripts python3 -m hopperplot.movie RUN_DIR [RUN_DIR2]
        [--out FILE.mp4|FILE.gif] [--color species|speed|force] [--fps N] [--dpi N]
        [--from T] [--to T]   (frame window, s since the outlet opened)

--out FILE.png writes one still: the first frame of the window (--from).

Each frame draws the grains as disks to scale, the walls, the baffles with the outlet
gap and the key area, with the time since the outlet opened and the outlet flow rate of
the last sample at or before the frame (m_S/s, from results.json's series). Two runs are
drawn at the same scale on the same clock: time since their outlet opened (the DEM and
Box2D pours take different times), frames at the snapshot times both runs have, within
half a sample. Clogging arches in results.json (`clogging.arches`, see
readers.read_arches) are outlined while they stand.

MP4 through ffmpeg (matplotlib's FFMpegWriter); a GIF (PillowWriter) when --out ends in
.gif or when ffmpeg is missing. The file is written beside its final name and renamed,
so an interrupted encoding leaves nothing half-written. Bad input: exit code 2, one line
naming the file and what is wrong, nothing written.
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys
import time
from pathlib import Path

from . import missing_dependency

if __name__ == "__main__" and (why := missing_dependency()):  # exit 2 with the fix, not a traceback
    print(why, file=sys.stderr)
    sys.exit(2)

import numpy as np  # noqa: E402

from . import readers, style  # noqa: E402
from .readers import MM, PlotInputError  # noqa: E402

# matplotlib's pyplot and animation load in the drawing code only: bad input is refused
# in a fraction of the time (the test suite checks a dozen refusals).

COLORS = ("species", "speed", "force")
FPS_RANGE = (1, 120)
DPI_RANGE = (20, 600)


def parse_args(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="hopper movie", description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="+", metavar="RUN_DIR", help="one or two directories of `hopper run --out`")
    p.add_argument("--out", help="movie file, .mp4 or .gif (default RUN_DIR/movie.mp4, .gif without ffmpeg)")
    p.add_argument("--color", default="species", help="species (default), speed or force")
    p.add_argument("--fps", default="25", help="frames per second, 1 to 120 (default 25)")
    p.add_argument("--dpi", default="100", help="dots per inch (default 100)")
    p.add_argument("--from", dest="t_from", default=None, help="first frame time, s since the outlet opened")
    p.add_argument("--to", dest="t_to", default=None, help="last frame time, s since the outlet opened")
    a = p.parse_args(argv)
    if len(a.runs) > 2:
        raise PlotInputError(f"at most two run directories, got {len(a.runs)}")
    if a.color not in COLORS:
        raise PlotInputError(f"--color: '{a.color}' is not one of {', '.join(COLORS)}")
    a.fps = _int_in("--fps", a.fps, FPS_RANGE)
    a.dpi = _int_in("--dpi", a.dpi, DPI_RANGE)
    a.t_from = _float("--from", a.t_from, -np.inf)
    a.t_to = _float("--to", a.t_to, np.inf)
    return a


def _int_in(flag: str, text: str, bounds: tuple[int, int]) -> int:
    try:
        v = int(text)
    except ValueError:
        raise PlotInputError(f"{flag}: '{text}' is not an integer") from None
    if not bounds[0] <= v <= bounds[1]:
        raise PlotInputError(f"{flag}: {v} is outside [{bounds[0]}, {bounds[1]}]")
    return v


def _float(flag: str, text: str | None, default: float) -> float:
    if text is None:
        return default
    try:
        return float(text)
    except ValueError:
        raise PlotInputError(f"{flag}: '{text}' is not a number") from None


def output_path(out: str | None, runs: list[readers.Run]) -> tuple[Path, str]:
    """The movie file and its format ('mp4' or 'gif'); GIF when ffmpeg is missing."""
    have_ffmpeg = shutil.which("ffmpeg") is not None
    if out is None:
        name = "movie" if len(runs) == 1 else f"movie_vs_{runs[1].path.resolve().name}"
        path = runs[0].path / f"{name}.{'mp4' if have_ffmpeg else 'gif'}"
    else:
        path = Path(out)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in ("mp4", "gif", "png"):
        raise PlotInputError(f"--out: {path}: the name must end in .mp4 or .gif (or .png: one still frame)")
    if not path.parent.is_dir():
        raise PlotInputError(f"--out: {path}: the directory {path.parent} does not exist")
    if fmt == "mp4" and not have_ffmpeg:
        path = path.with_suffix(".gif")
        print(f"note: ffmpeg not found (bash scripts/setup.sh installs it); writing a GIF: {path}", file=sys.stderr)
        fmt = "gif"
    return path, fmt


def match_frames(runs: list[readers.Run]) -> list[tuple[float, list[int]]]:
    """Frames as (time since the outlet opened, snapshot index per run).

    One run: every snapshot. Two: the snapshot times both have, within half a sample."""
    rel = [r.snapshot_times_s - r.open_time_s for r in runs]
    if len(runs) == 1:
        return [(float(t), [k]) for k, t in enumerate(rel[0])]
    tol = 0.5 * min(r.hopper.sample_interval_s for r in runs)
    frames = []
    for i, t in enumerate(rel[0]):
        j = int(np.argmin(np.abs(rel[1] - t)))
        if abs(rel[1][j] - t) <= tol:
            frames.append((float(t), [i, j]))
    if not frames:
        a, b = runs
        raise PlotInputError(
            f"{a.path} and {b.path}: no snapshots at common times (within half a sample, {tol:g} s): "
            f"{a.path} has {len(rel[0])} at {rel[0][0]:.4g}..{rel[0][-1]:.4g} s, {b.path} has {len(rel[1])} at "
            f"{rel[1][0]:.4g}..{rel[1][-1]:.4g} s since the outlet opened")
    return frames


def colour_scale(runs, frames, color: str):
    """One colour scale for every frame and panel: 0 to the 99th percentile, over up to
    20 frames, of the grains in the pile (above the baffles, below the settled surface),
    so the recycled grains falling in at the top do not wash out the flow."""
    if color == "species":
        return None
    pick = np.unique(np.linspace(0, len(frames) - 1, min(20, len(frames))).astype(int))
    values = []
    for f in pick:
        for run, k in zip(runs, frames[f][1]):
            s = readers.read_snapshot(run.snapshot_files[k])
            top = run.results.get("fill", {}).get("pile_top_mm", run.hopper.height_m * MM) / MM
            inside = (s.y_m > run.hopper.baffle_height_m) & (s.y_m < top - 2 * run.hopper.small_diameter_m)
            values.append(grain_values(s, run, color)[inside])
    v = np.concatenate(values) if values else np.zeros(0)
    top = float(np.percentile(v, 99)) if v.size else 1.0
    from matplotlib.colors import Normalize

    return Normalize(0.0, top if top > 0 else 1.0)


def grain_values(s: readers.Snapshot, run: readers.Run, color: str) -> np.ndarray:
    if color == "speed":
        return s.speed_m_s
    return s.f_sum_n / run.hopper.force_unit_n  # f_sum / (m_S g*)


class MovieFigure:
    """The figure: one panel per run, a shared colour bar or species legend, a clock."""

    def __init__(self, runs: list[readers.Run], color: str, norm, dpi: int):
        import matplotlib
        import matplotlib.pyplot as plt
        from matplotlib.patches import Patch

        style.apply_style()
        self.runs, self.color, self.norm = runs, color, norm
        h0 = runs[0].hopper
        aspect = max(r.hopper.height_m for r in runs) / max(r.hopper.width_m for r in runs)
        n = len(runs)
        # Size from the hopper's aspect (panels 6 in tall, at most 4 in wide), rounded to
        # even pixels (H.264 needs them).
        panel_h = min(6.0, 4.0 * aspect)
        panel_w = panel_h / aspect
        side_w = 1.0 if norm is not None else 1.9
        w_in, h_in = n * (panel_w + 0.6) + side_w, panel_h + 1.4
        w_px, h_px = 2 * round(w_in * dpi / 2), 2 * round(h_in * dpi / 2)
        self.fig = plt.figure(figsize=(w_px / dpi, h_px / dpi), dpi=dpi, layout="constrained")
        # A last, narrow column holds the colour bar or the species legend.
        ratio = 0.12 if norm is not None else side_w / panel_w
        gs = self.fig.add_gridspec(1, n + 1, width_ratios=[1] * n + [ratio])
        self.axes = [self.fig.add_subplot(gs[0, 0])]
        self.axes += [self.fig.add_subplot(gs[0, k], sharex=self.axes[0], sharey=self.axes[0]) for k in range(1, n)]
        side = self.fig.add_subplot(gs[0, n])
        self.cmap = matplotlib.colormaps[style.SPEED_CMAP if color == "speed" else style.FORCE_CMAP]
        for ax, run in zip(self.axes, runs):
            style.draw_hopper(ax, run.hopper)
            style.set_hopper_view(ax, run.hopper)
        for ax in self.axes[1:]:
            ax.set_ylabel("")
        big = max((r.hopper for r in runs), key=lambda h: h.width_m * h.height_m)
        style.set_hopper_view(self.axes[0], big)  # shared axes: one scale for both panels
        engines = [r.engine for r in runs]
        same = len(set(engines)) < len(engines)  # two runs of one engine: say which is which
        self.titles = [style.engine_title(r.engine) + (f" ({r.path.resolve().name})" if same else "") for r in runs]
        if norm is not None:
            sm = plt.cm.ScalarMappable(norm=norm, cmap=self.cmap)
            cb = self.fig.colorbar(sm, cax=side, extend="max")
            cb.set_label(style.LABELS[color])
        else:
            handles = [Patch(fc=c, ec="none", label=f"{name}, d = {d * MM:.3g} mm") for name, c, d in
                       zip(style.SPECIES_NAMES, style.SPECIES_COLORS, (h0.small_diameter_m, h0.big_diameter_m))]
            handles.append(Patch(fc="none", ec=style.KEY_AREA_COLOR, lw=1.3, label="key area"))
            if any(r.arches for r in runs):
                handles.append(Patch(fc="none", ec=style.ARCH_COLOR, lw=2, label="clogging arch"))
            side.axis("off")
            side.legend(handles=handles, loc="center left", frameon=False, borderaxespad=0, handlelength=1.2)
        self.clock = self.fig.suptitle(" ")
        self.sample_s = runs[0].hopper.sample_interval_s
        self.dynamic = []
        self.frozen = False

    def draw(self, t_open_s: float, snaps: list[readers.Snapshot]) -> None:
        for a in self.dynamic:
            a.remove()
        self.dynamic = []
        for ax, run, s, title in zip(self.axes, self.runs, snaps, self.titles):
            if self.color == "species":
                fc = np.array(style.SPECIES_COLORS)[np.clip(s.species, 0, 1)]
            else:
                fc = self.cmap(self.norm(grain_values(s, run, self.color)))
            self.dynamic.append(style.grain_disks(ax, s.x_m, s.y_m, s.radius_m, facecolors=fc))
            t_abs = run.open_time_s + t_open_s
            q = run.flow_rate_at(t_abs)
            flow = f"Q = {q:.0f} $m_S$/s" if q is not None else "Q: transient"
            arch = run.arch_at(t_abs)
            if arch is not None:
                on = np.isin(s.id, arch.grain_ids)
                self.dynamic.append(style.grain_disks(ax, s.x_m[on], s.y_m[on], s.radius_m[on], facecolors="none",
                                                      edgecolor=style.ARCH_COLOR, lw=2.0, zorder=5))
                flow += f", arch of {len(arch.grain_ids)}"
            ax.set_title(f"{title}\n{flow}")
        self.clock.set_text(f"t = {t_open_s:.3f} s since the outlet opened\n"
                            f"Q: outlet flow rate of the last {self.sample_s:g} s sample")
        if not self.frozen:  # lay out once: every frame keeps the same geometry
            self.fig.canvas.draw()
            self.fig.set_layout_engine("none")
            self.frozen = True


def write_movie(runs, frames, color: str, fps: int, dpi: int, path: Path, fmt: str, scale_frames=None) -> dict:
    """Encodes `frames`; the colour scale comes from `scale_frames` (default: frames), so
    a still and a movie of a window of the same runs share one scale."""
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt
    from matplotlib import animation

    norm = colour_scale(runs, scale_frames or frames, color)
    mf = MovieFigure(runs, color, norm, dpi)
    tmp = path.with_name(f".{path.stem}.tmp{os.getpid()}{path.suffix}")
    writer = None if fmt == "png" else (animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p", "-crf", "23"])
              if fmt == "mp4" else animation.PillowWriter(fps=fps))
    t0 = time.perf_counter()
    if fmt == "png":  # a still: the first frame of the window
        mf.draw(frames[0][0], [readers.read_snapshot(run.snapshot_files[i]) for run, i in zip(runs, frames[0][1])])
        try:
            mf.fig.savefig(tmp, dpi=dpi)
            os.replace(tmp, path)
        finally:
            if tmp.exists():
                tmp.unlink()
        w, h = mf.fig.canvas.get_width_height()
        plt.close(mf.fig)
        return {"frames": 1, "wall_s": time.perf_counter() - t0, "read_s": 0.0, "width_px": w, "height_px": h}
    tty = sys.stderr.isatty()
    read_s = 0.0
    try:
        with writer.saving(mf.fig, str(tmp), dpi):
            for k, (t, idx) in enumerate(frames):
                r0 = time.perf_counter()
                snaps = [readers.read_snapshot(run.snapshot_files[i]) for run, i in zip(runs, idx)]
                read_s += time.perf_counter() - r0
                mf.draw(t, snaps)
                writer.grab_frame()
                if tty:
                    print(f"\rencoding frame {k + 1}/{len(frames)}", end="", file=sys.stderr, flush=True)
        if tty:
            print(file=sys.stderr)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    wall = time.perf_counter() - t0
    w, h = mf.fig.canvas.get_width_height()
    plt.close(mf.fig)
    return {"frames": len(frames), "wall_s": wall, "read_s": read_s, "width_px": w, "height_px": h}


def main(argv: list[str] | None = None) -> int:
    try:
        a = parse_args(sys.argv[1:] if argv is None else argv)
        runs = [readers.read_run(d) for d in a.runs]
        every = match_frames(runs)
        frames = [f for f in every if a.t_from - 1e-9 <= f[0] <= a.t_to + 1e-9]
        if not frames:
            raise PlotInputError(f"--from {a.t_from:g} --to {a.t_to:g}: no snapshot of {a.runs[0]} in that window")
        path, fmt = output_path(a.out, runs)
        stats = write_movie(runs, frames, a.color, a.fps, a.dpi, path, fmt, scale_frames=every)
    except PlotInputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    n = stats["frames"]
    print(f"wrote {path}: {n} frame{'s' if n != 1 else ''}, {stats['width_px']} x {stats['height_px']} px, {a.fps} fps; "
          f"{stats['wall_s'] / n:.3f} s per frame ({stats['read_s'] / n:.3f} s reading snapshots)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
