"""The one figure style of the project, and the readers every plot starts from.

Every figure of the project (movies, the paper figures of `figures.py`, trade plots) uses
this module, so a grain, a wall, a unit or a colour means the same thing everywhere:

- `apply_style()` sets matplotlib's rcParams (fonts legible at a glance on a slide or a
  README: 11 pt text, 12 pt titles); `new_figure()` makes a figure in that style.
- Colours: `SPECIES_COLORS` (Okabe-Ito blue / orange, safe for colour-blind readers),
  `SPEED_CMAP` (viridis: stagnant zones dark, fast flow bright), `FORCE_CMAP` (magma_r:
  unloaded grains pale, force arches dark).
- `LABELS`: axis labels with their units, one spelling for each quantity.
- `read_run(dir)`: a run directory of `hopper run --out DIR` (results.json, the snapshot
  list with times, the flow-rate series, the hopper geometry of the resolved scene).
- `read_results(path)`: a results.json (or the run directory holding one) without
  requiring snapshots, for the figures; `read_fields()`: its fields.bin grids. Both
  check the file through `read_results_json`, the one reader of results.json.
- `read_snapshot(csv)`: one snapshot as SI arrays; `draw_hopper()`, `grain_disks()`:
  walls, baffles, key area and grains drawn to scale in millimetres.

Lengths are stored in metres (as in the engine) and drawn in millimetres. The readers
need numpy only; matplotlib's heavier modules load in the drawing functions, so a tool
refuses bad input fast.
"""
from __future__ import annotations

import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib
import numpy as np

MM = 1e3  # drawn coordinates are millimetres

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

SPECIES_NAMES = ("small", "big")
SPECIES_COLORS = ("#0072B2", "#E69F00")  # Okabe-Ito blue (small), orange (big)
SPEED_CMAP = "viridis"
FORCE_CMAP = "magma_r"
PACKING_CMAP = "cividis"  # perceptually even: loose (dark) to dense (bright)
STREAM_COLOR = "white"
NAN_COLOR = "#d9d9d9"  # grid cells no grain visited
WALL_COLOR = "black"
KEY_AREA_COLOR = "black"
ARCH_COLOR = "#D62728"
ENGINE_TITLES = {"dem": "DEM (Hertz-Mindlin)", "box2d": "Box2D (rigid bodies)"}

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


def engine_title(engine: str) -> str:
    return ENGINE_TITLES.get(engine, engine)


# --- readers -------------------------------------------------------------------------
class PlotInputError(Exception):
    """Bad input: the message names the file or directory and what is wrong (exit code 2)."""


@dataclass(frozen=True)
class Hopper:
    """The hopper and grains of a resolved scene, SI units (SPEC 1-2)."""

    kind: str
    width_m: float
    height_m: float
    thickness_m: float
    baffle_height_m: float
    outlet_m: float
    small_diameter_m: float
    size_ratio: float
    density_kg_m3: float
    g_m_s2: float
    tilt_deg: float
    sample_interval_s: float
    transient_s: float

    @property
    def small_mass_kg(self) -> float:
        """m_S = rho pi (d_S/2)^2 T, as core/scene.cpp."""
        return self.density_kg_m3 * math.pi * (0.5 * self.small_diameter_m) ** 2 * self.thickness_m

    @property
    def g_star_m_s2(self) -> float:
        """g* = g sin(tilt)."""
        return self.g_m_s2 * math.sin(math.radians(self.tilt_deg))

    @property
    def force_unit_n(self) -> float:
        """m_S g*: the unit of the paper's force maps."""
        return self.small_mass_kg * self.g_star_m_s2

    @property
    def big_diameter_m(self) -> float:
        return self.small_diameter_m * self.size_ratio

    @property
    def key_inner_radius_m(self) -> float:
        return 0.5 * self.outlet_m

    @property
    def key_width_m(self) -> float:
        """sigma = 2 d_S (SPEC 6)."""
        return 2.0 * self.small_diameter_m


def read_hopper(resolved_toml: str, where: str = "resolved scene") -> Hopper:
    """The geometry from the resolved TOML of results.json (every key present)."""
    try:
        t = tomllib.loads(resolved_toml)
        return Hopper(
            kind=t["scene"]["kind"],
            width_m=t["hopper"]["width_mm"] / MM,
            height_m=t["hopper"]["height_mm"] / MM,
            thickness_m=t["hopper"]["thickness_mm"] / MM,
            baffle_height_m=t["hopper"]["baffle_height_mm"] / MM,
            outlet_m=t["hopper"]["outlet_mm"] / MM,
            small_diameter_m=t["grains"]["small_diameter_mm"] / MM,
            size_ratio=t["grains"]["size_ratio"],
            density_kg_m3=t["grains"]["density_kg_m3"],
            g_m_s2=t["gravity"]["g_m_s2"],
            tilt_deg=t["gravity"]["tilt_deg"],
            sample_interval_s=t["run"]["sample_interval_s"],
            transient_s=t["run"]["transient_s"],
        )
    except tomllib.TOMLDecodeError as e:
        raise PlotInputError(f"{where}: scene.resolved_toml is not TOML: {e}") from None
    except (KeyError, TypeError) as e:
        raise PlotInputError(f"{where}: scene.resolved_toml lacks {e}") from None


@dataclass(frozen=True)
class Arch:
    """A clogging arch: grains `grain_ids` block the outlet from `t_s` until `end_s`."""

    t_s: float
    end_s: float
    grain_ids: tuple[int, ...]


@dataclass
class Run:
    """A run directory of `hopper run --out DIR`."""

    path: Path
    results: dict
    engine: str
    hopper: Hopper
    snapshot_times_s: np.ndarray  # simulated time of each snapshot, increasing
    snapshot_files: list[Path]  # the CSV of each snapshot
    t_s: np.ndarray  # flow-rate series: end of each sample
    flow_rate_ms_per_s: np.ndarray
    open_time_s: float  # when the outlet opened (the movie clock's zero)
    arches: list[Arch] = field(default_factory=list)

    def flow_rate_at(self, t_s: float) -> float | None:
        """The outlet flow rate of the last sample ending at or before t_s (None before the first)."""
        k = int(np.searchsorted(self.t_s, t_s + 1e-9, side="right")) - 1
        return float(self.flow_rate_ms_per_s[k]) if k >= 0 and k < len(self.flow_rate_ms_per_s) else None

    def arch_at(self, t_s: float) -> Arch | None:
        for a in self.arches:
            if a.t_s - 1e-9 <= t_s < a.end_s:
                return a
        return None


_TIME_HEADER = re.compile(r"#\s*t_s\s*=\s*([-+0-9.eE]+)")


def snapshot_time_s(csv: Path) -> float:
    """The time in a snapshot CSV's first line (`# t_s = 0.485, step = 485000`)."""
    with open(csv) as f:
        m = _TIME_HEADER.match(f.readline())
    if not m:
        raise PlotInputError(f"{csv}: not a hopper snapshot (no '# t_s = ...' first line)")
    return float(m.group(1))


def read_arches(results: dict, where: str) -> list[Arch]:
    """Clogging arches from results.json, when the run has them.

    Expected shape (written by the clogging measurement):
        "clogging": {"arches": [{"t_s": 1.234, "end_s": 1.5, "grain_ids": [12, 57, 301]}, ...]}
    `t_s` is the simulated time (the clock of series.t_s and the snapshots) at which the
    clog began; `end_s`, optional, when it was cleared (default: the next arch's t_s, or
    forever for the last one). Frames in [t_s, end_s) outline the arch's grains.
    """
    clog = results.get("clogging")
    if clog is None:  # schema 2: the clogging measurement's extra
        clog = results.get("measurements", {}).get("clogging", {}).get("extra")
    if clog is None or "arches" not in clog:
        return []
    raw = clog["arches"]
    if not isinstance(raw, list):
        raise PlotInputError(f"{where}: clogging.arches must be a list of {{t_s, grain_ids}}")
    arches = []
    try:
        items = sorted(raw, key=lambda a: float(a["t_s"]))
        for k, a in enumerate(items):
            nxt = float(items[k + 1]["t_s"]) if k + 1 < len(items) else math.inf
            ids = tuple(int(i) for i in a["grain_ids"])
            arches.append(Arch(float(a["t_s"]), float(a.get("end_s", nxt)), ids))
    except (KeyError, TypeError, ValueError) as e:
        raise PlotInputError(f"{where}: clogging.arches: each arch needs t_s and grain_ids ({e!r})") from None
    return arches


def flow_series(results: dict) -> tuple[np.ndarray, np.ndarray]:
    """(t_s, outlet flow rate in m_S/s) of a results file, schema version 2 or 1."""
    if results.get("schema_version", 1) >= 2:
        m = results.get("measurements", {}).get("outlet_flow", {})
        flow = m.get("series", {}).get("flow_rate", {}).get("values", [])
        return np.asarray(results.get("t_s", []), dtype=float), np.asarray(flow, dtype=float)
    series = results.get("series", {})
    return (np.asarray(series.get("t_s", []), dtype=float),
            np.asarray(series.get("outlet_flow_rate_mS_per_s", []), dtype=float))


def outlet_open_time_s(h: Hopper, t_s: np.ndarray) -> float | None:
    """When the outlet opened, from the measured series (None without one).

    The protocol writes snapshot 0 when the outlet opens; the series says the same
    independently: its first sample ends one sample interval after the transient."""
    if not len(t_s):
        return None
    return float(t_s[0] - h.sample_interval_s - (h.transient_s if h.kind == "hopper" else 0.0))


SCHEMA_VERSIONS = (1, 2)


def read_results_json(rf: Path) -> dict:
    """results.json as a dict, checked: JSON, schema "hopper-results", version 1 or 2, a
    resolved scene. Raises PlotInputError naming the file."""
    try:
        results = json.loads(rf.read_text())
    except OSError as e:
        raise PlotInputError(f"{rf}: unreadable ({e.strerror})") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise PlotInputError(f"{rf}: not JSON ({e})") from None
    if not isinstance(results, dict) or results.get("schema") != "hopper-results":
        raise PlotInputError(f"{rf}: not a hopper-results file (schema is not \"hopper-results\")")
    version = results.get("schema_version")
    if version not in SCHEMA_VERSIONS:
        raise PlotInputError(f"{rf}: schema_version {version!r} is not 1 or 2 (a newer hopper wrote it?)")
    scene = results.get("scene")
    if not isinstance(scene, dict) or not isinstance(scene.get("resolved_toml"), str):
        raise PlotInputError(f"{rf}: lacks scene.resolved_toml")
    return results


@dataclass
class ResultsFile:
    """One results.json and the run directory around it (fields.bin, snapshots/)."""

    path: Path  # the results.json
    results: dict
    engine: str
    hopper: Hopper
    scene: dict  # the resolved scene, parsed

    @property
    def dir(self) -> Path:
        return self.path.parent

    @property
    def schema_version(self) -> int:
        return int(self.results["schema_version"])

    def measurement(self, name: str) -> dict | None:
        """measurements[name] of schema 2 (None if absent or schema 1)."""
        if self.schema_version < 2:
            return None
        m = self.results.get("measurements", {}).get(name)
        return m if isinstance(m, dict) else None

    def snapshot_files(self) -> list[Path]:
        return sorted((self.dir / "snapshots").glob("snap_*.csv"))


def read_results(path: str | Path) -> ResultsFile:
    """A results.json, or a run directory holding one; raises PlotInputError naming the file."""
    p = Path(path)
    if p.is_dir():
        p = p / "results.json"
        if not p.is_file():
            raise PlotInputError(f"{p}: missing (not a directory written by `hopper run --out`)")
    elif not p.exists():
        raise PlotInputError(f"{p}: no such file or directory")
    results = read_results_json(p)
    text = results["scene"]["resolved_toml"]
    hopper = read_hopper(text, str(p))
    return ResultsFile(path=p, results=results, engine=str(results.get("engine", "?")), hopper=hopper,
                       scene=tomllib.loads(text))


@dataclass
class Fields:
    """The "fields" measurement: time-averaged grids over the hopper (schema 2).

    Each array is (ny, nx), row iy = 0 at the bottom; cell (ix, iy) spans
    [x0 + ix cell, x0 + (ix + 1) cell] x [y0 + iy cell, ...] in mm. NaN: no grain area."""

    nx: int
    ny: int
    x0_mm: float
    y0_mm: float
    cell_mm: float
    samples: int
    arrays: dict  # name -> np.ndarray (ny, nx)

    @property
    def extent_mm(self) -> tuple[float, float, float, float]:
        """(left, right, bottom, top) for imshow(origin="lower")."""
        return (self.x0_mm, self.x0_mm + self.nx * self.cell_mm, self.y0_mm, self.y0_mm + self.ny * self.cell_mm)

    def centres_mm(self) -> tuple[np.ndarray, np.ndarray]:
        return (self.x0_mm + (np.arange(self.nx) + 0.5) * self.cell_mm,
                self.y0_mm + (np.arange(self.ny) + 0.5) * self.cell_mm)


def read_fields(rf: ResultsFile) -> Fields | None:
    """The fields grids of a results file (None when it has no "fields" measurement).

    Raises PlotInputError naming the file when the sidecar is missing or its size is not
    nx * ny * len(arrays) float64 values."""
    m = rf.measurement("fields")
    if m is None:
        return None
    ex = m.get("extra", {})
    try:
        nx, ny = int(ex["nx"]), int(ex["ny"])
        names = [str(a) for a in ex["arrays"]]
        x0, y0, cell = float(ex["x0_mm"]), float(ex["y0_mm"]), float(ex["cell_mm"])
        file = rf.dir / str(ex.get("file", "fields.bin"))
    except (KeyError, TypeError, ValueError) as e:
        raise PlotInputError(f"{rf.path}: measurements.fields.extra lacks or mangles {e} "
                             "(needs file, nx, ny, x0_mm, y0_mm, cell_mm, arrays)") from None
    if nx <= 0 or ny <= 0 or not names or not cell > 0:
        raise PlotInputError(f"{rf.path}: measurements.fields.extra: nx = {nx}, ny = {ny}, cell_mm = {cell:g}, "
                             f"{len(names)} arrays (all must be positive)")
    try:
        raw = file.read_bytes()
    except OSError as e:
        raise PlotInputError(f"{file}: unreadable ({e.strerror}); {rf.path} names it as the fields file") from None
    want = 8 * nx * ny * len(names)
    if len(raw) != want:
        raise PlotInputError(f"{file}: {len(raw)} bytes, but nx * ny * arrays = {nx} * {ny} * {len(names)} "
                             f"float64 values are {want} bytes")
    data = np.frombuffer(raw, dtype="<f8").reshape(len(names), ny, nx)
    return Fields(nx=nx, ny=ny, x0_mm=x0, y0_mm=y0, cell_mm=cell, samples=int(ex.get("samples", 0) or 0),
                  arrays={n: data[k] for k, n in enumerate(names)})


def read_run(path: str | Path) -> Run:
    """Reads a run directory; raises PlotInputError naming the file when it is not one."""
    d = Path(path)
    if not d.is_dir():
        raise PlotInputError(f"{d}: no such run directory")
    rf = d / "results.json"
    if not rf.is_file():
        raise PlotInputError(f"{rf}: missing (not a directory written by `hopper run --out`)")
    results = read_results_json(rf)
    scene = results["scene"]
    hopper = read_hopper(scene["resolved_toml"], str(rf))
    files = sorted((d / "snapshots").glob("snap_*.csv"))
    if not files:
        raise PlotInputError(f"{d}: the run has no snapshots ({d / 'snapshots'}/snap_*.csv; "
                             "set output.snapshot_interval_s > 0 and output.csv = true)")
    times = np.array([snapshot_time_s(f) for f in files])
    order = np.argsort(times, kind="stable")
    t_s, flow = flow_series(results)
    open_time = outlet_open_time_s(hopper, t_s)
    if open_time is None:
        open_time = float(times[order[0]])
    return Run(path=d, results=results, engine=str(results.get("engine", "?")), hopper=hopper,
               snapshot_times_s=times[order], snapshot_files=[files[k] for k in order], t_s=t_s,
               flow_rate_ms_per_s=flow, open_time_s=float(open_time), arches=read_arches(results, str(rf)))


@dataclass
class Snapshot:
    """One snapshot CSV as SI arrays (io/snapshot_writer.cpp's columns), active grains only."""

    t_s: float
    id: np.ndarray
    species: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    vx_m_s: np.ndarray
    vy_m_s: np.ndarray
    radius_m: np.ndarray
    f_sum_n: np.ndarray

    @property
    def speed_m_s(self) -> np.ndarray:
        return np.hypot(self.vx_m_s, self.vy_m_s)


def read_snapshot(csv: Path) -> Snapshot:
    t = snapshot_time_s(csv)
    with open(csv) as f:
        f.readline()
        header = f.readline().strip().split(",")
        try:
            data = np.loadtxt(f, delimiter=",", ndmin=2)
        except ValueError as e:
            raise PlotInputError(f"{csv}: unreadable snapshot ({e})") from None
    col = {name: k for k, name in enumerate(header)}
    need = ("id", "species", "x_mm", "y_mm", "vx_m_s", "vy_m_s", "diameter_mm", "f_sum_N")
    missing = [n for n in need if n not in col]
    if missing:
        raise PlotInputError(f"{csv}: snapshot lacks the columns {', '.join(missing)}")
    if data.shape[0] == 0:
        data = np.zeros((0, len(header)))
    keep = data[:, col["active"]] != 0 if "active" in col else np.ones(len(data), bool)
    d = data[keep]
    return Snapshot(t_s=t, id=d[:, col["id"]].astype(np.int64), species=d[:, col["species"]].astype(np.int64),
                    x_m=d[:, col["x_mm"]] / MM, y_m=d[:, col["y_mm"]] / MM, vx_m_s=d[:, col["vx_m_s"]],
                    vy_m_s=d[:, col["vy_m_s"]], radius_m=0.5 * d[:, col["diameter_mm"]] / MM,
                    f_sum_n=d[:, col["f_sum_N"]])


# --- drawing -------------------------------------------------------------------------
def draw_hopper(ax, h: Hopper, key_area: bool = True, wall_lw: float = 2.0) -> None:
    """Side walls, the two baffles at Hb with the outlet gap, and the key area (SPEC 6:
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
