"""Every file the figures read, and only here: each reader checks what it reads and
raises PlotInputError naming the file and what is wrong (the tools exit 2 on it).

- `read_results(path)`: a results.json (or the run directory holding one; a fill folder's
  fill.json when it has no results.json), checked by
  `read_results_json`; `read_avalanches(results)`: a clog run's avalanche sizes, survival
  function, <s> with its interval and the tail fit; `read_fields(results)`: its fields.bin grids (None with the reason
  when the results have none or the file is missing); `read_run(dir)`: a run directory
  with its snapshot list (for movies); `read_snapshot(csv)`: one snapshot as SI arrays;
  `critical_height(rf)`: the columns' H_c, a crossing or a lower bound;
  `pile_structure(rf)`: the settled pile's per-grain psi_6 (the CSV that `hopper export
  structure` writes with the C++ rules, measure/structure.hpp; read by `read_pile_structure`).
- `read_sweep_table(path)`: a sweep's table.json, run paths resolved against the table's
  folder (falling back to the path as written); `read_beverloo(path)`: the sweep's C++
  Beverloo fits (study/sweep_table.cpp + measure/beverloo_fit.cpp); `read_clogging_study(path)`:
  clogging_study.json of `hopper clog-study`; `read_verdict(path)`: verdict.json of
  `hopper compare --report`; `read_compare_plan(path)`, `read_compare_field(...)`: the
  plot plan that `hopper compare` writes and its field grids; `read_tradeoff(dir)`: the
  `hopper tradeoff` table.

Lengths are stored in metres (as in the engine); MM converts to the millimetres figures
draw in. numpy only: no matplotlib, so a tool refuses bad input fast.
"""
from __future__ import annotations

import csv
import json
import math
import os
import re
import subprocess
import tempfile
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

MM = 1e3  # drawn coordinates are millimetres


class PlotInputError(Exception):
    """Bad input: the message names the file or directory and what is wrong (exit code 2)."""


def read_json(path: Path):
    """A JSON file's value; PlotInputError naming the file when it is unreadable or not JSON."""
    try:
        return json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise PlotInputError(f"{path}: no such file") from None
    except OSError as e:
        raise PlotInputError(f"{path}: unreadable ({e.strerror})") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise PlotInputError(f"{path}: not JSON ({e})") from None


def _file_in(path: str | Path, name: str) -> Path:
    """path itself, or path/name when path is a folder."""
    p = Path(path)
    return p / name if p.is_dir() else p


# --- one run ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Hopper:
    """The hopper and grains of a resolved scene, SI units (physics.md §1-2)."""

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
        """sigma = 2 d_S (physics.md §6)."""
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


@dataclass
class Avalanches:
    """A clog run's avalanche statistics, as measure/clogging.cpp wrote them (schema 2
    measurements.clogging): the complete avalanches' sizes, the survival function, <s> with
    its reported 95 % interval (Student t, cut at 1 grain when `ci_clamped`: physics.md §6.6)
    and the geometric tail fitted from `tail_start` on (None when the run has no tail fit)."""

    sizes: np.ndarray  # grains, record order
    survival_size: np.ndarray  # distinct sizes, ascending
    survival_p: np.ndarray  # P(S >= size)
    mean: float
    ci: tuple[float, float]
    ci_clamped: bool
    tail_start: float | None
    tail_scale: float | None
    tail_scale_err: float | None
    tail_count: int | None


def read_avalanches(results: dict, where: str) -> Avalanches | None:
    """The avalanche statistics of a clog run (results.json's clogging measurement); None
    when it has fewer than 2 complete avalanches (a flow run, or a run too short), and
    PlotInputError naming `where` when the numbers are malformed."""
    m = results.get("measurements", {}).get("clogging")
    if not isinstance(m, dict):
        return None
    v, ex = m.get("values", {}), m.get("extra", {})
    sizes = ex.get("avalanche_sizes")
    if sizes is None or v.get("mean_size") is None:
        return None
    if not isinstance(sizes, list) or any(not isinstance(x, int) or x < 0 for x in sizes):
        raise PlotInputError(f"{where}: clogging.extra.avalanche_sizes must be a list of sizes >= 0 (grains)")
    if len(sizes) < 2:
        return None
    sv = ex.get("survival") or {}
    ss, sp = sv.get("size"), sv.get("probability")
    if not isinstance(ss, list) or not isinstance(sp, list) or len(ss) != len(sp) or not ss:
        raise PlotInputError(f"{where}: clogging.extra.survival needs equal, non-empty size and probability lists")

    def num(key):
        x = v.get(key)
        if x is None:
            return None
        if not isinstance(x, (int, float)) or not math.isfinite(x):
            raise PlotInputError(f"{where}: clogging.values.{key} is not a finite number ({x!r})")
        return float(x)

    mean, lo, hi = num("mean_size"), num("mean_size_ci_lower"), num("mean_size_ci_upper")
    if lo is None or hi is None or not lo <= mean <= hi:
        raise PlotInputError(f"{where}: clogging.values needs mean_size_ci_lower <= mean_size <= mean_size_ci_upper "
                             f"(got {lo}, {mean}, {hi})")
    scale = num("tail_scale")
    count = num("tail_count")
    return Avalanches(sizes=np.asarray(sizes, int), survival_size=np.asarray(ss, float),
                      survival_p=np.asarray(sp, float), mean=mean, ci=(lo, hi),
                      ci_clamped=(num("mean_size_ci_clamped") or 0) > 0,
                      tail_start=num("tail_start") if scale else None, tail_scale=scale,
                      tail_scale_err=num("tail_scale_err") if scale else None,
                      tail_count=int(count) if scale and count is not None else None)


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
    results = read_json(rf)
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
    pile_file_cache: tuple | None = None  # pile_structure()'s answer, measured once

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

    @property
    def is_fill(self) -> bool:
        """A folder of `hopper fill` (fill.json, pile.bin): a pile, no flow."""
        return self.path.name == "fill.json"


@dataclass
class CriticalHeight:
    """H_c of a run's columns (measure/columns.hpp): a crossing with its error bar, or a
    lower bound (E and B differ up to the top cell: H_c >= value, no error bar)."""

    value_mm: float | None  # None: not measured (note says why)
    err_mm: float | None
    lower_bound: bool
    note: str

    def label(self) -> str:
        if self.value_mm is None:
            return "$H_c$: not found" + (f" ({self.note})" if self.note else "")
        if self.lower_bound:
            return f"$H_c \\geq$ {self.value_mm:.0f} mm (lower bound: E and B differ up to the column top)"
        if self.err_mm is None:
            return f"$H_c$ = {self.value_mm:.0f} mm (no error bar)"
        return f"$H_c$ = {self.value_mm:.0f} $\\pm$ {self.err_mm:.0f} mm"


def critical_height(rf: "ResultsFile") -> CriticalHeight | None:
    """The columns' H_c, None without a columns measurement. Results older than
    critical_height_kind say only critical_height_at_top (their error of 0 is dropped)."""
    m = rf.measurement("columns")
    if m is None:
        return None
    vals, extra = m.get("values", {}) or {}, m.get("extra", {}) or {}
    hc, err = _num(vals.get("critical_height_mm")), _num(vals.get("critical_height_err_mm"))
    kind = extra.get("critical_height_kind") or ("lower_bound" if extra.get("critical_height_at_top") else "")
    note = extra.get("critical_height_note") or ""
    lower = kind == "lower_bound" and math.isfinite(hc)
    return CriticalHeight(value_mm=hc if math.isfinite(hc) else None,
                          err_mm=err if math.isfinite(err) and not lower else None,
                          lower_bound=lower, note=str(note))


def read_results(path: str | Path) -> ResultsFile:
    """A results.json, or a run directory holding one; raises PlotInputError naming the file."""
    p = Path(path)
    if p.is_dir():
        if not (p / "results.json").is_file() and (p / "fill.json").is_file():
            p = p / "fill.json"  # a fill folder (hopper fill --out DIR)
        else:
            p = p / "results.json"
        if not p.is_file():
            raise PlotInputError(f"{p}: missing (not a directory written by `hopper run --out` or `hopper fill --out`)")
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
    # The per-grain scalar force_mS_gstar averages (extra.force_scalar): "mean_grain_contact"
    # or "sum_all_contacts"; results before issue 18 name none and summed every contact.
    force_scalar: str = "sum_all_contacts"

    @property
    def extent_mm(self) -> tuple[float, float, float, float]:
        """(left, right, bottom, top) for imshow(origin="lower")."""
        return (self.x0_mm, self.x0_mm + self.nx * self.cell_mm, self.y0_mm, self.y0_mm + self.ny * self.cell_mm)

    def centres_mm(self) -> tuple[np.ndarray, np.ndarray]:
        return (self.x0_mm + (np.arange(self.nx) + 0.5) * self.cell_mm,
                self.y0_mm + (np.arange(self.ny) + 0.5) * self.cell_mm)


def read_fields(results: "ResultsFile | str | Path") -> tuple[Fields | None, str]:
    """The fields grids beside a results.json: (Fields, "") or (None, why) when the results
    have no "fields" measurement or its file (fields.bin) is missing.

    Raises PlotInputError naming the file when the measurement is malformed, the file is
    unreadable, or its size is not nx * ny * len(arrays) float64 values."""
    rf = results if isinstance(results, ResultsFile) else read_results(results)
    m = rf.measurement("fields")
    if m is None:
        why = " (schema 1 results carry the flow series only)" if rf.schema_version < 2 else ""
        return None, f"{rf.path} has no \"fields\" measurement{why}"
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
    if not file.exists():
        return None, f"{file}: missing ({rf.path} names it as its fields file)"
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
                  arrays={n: data[k] for k, n in enumerate(names)},
                  force_scalar=str(ex.get("force_scalar") or "sum_all_contacts")), ""


@dataclass
class PileStructure:
    """A pile's per-grain structure (interop/structure_export.hpp): one entry per active grain,
    SI units, and the "# key = value" lines (scene, fill_protocol, bulk_region_m, pile_* over
    the bulk region by the observer's rule)."""

    csv: Path
    meta: dict
    x_m: np.ndarray
    y_m: np.ndarray
    radius_m: np.ndarray
    species: np.ndarray
    psi6_abs: np.ndarray
    neighbours: np.ndarray
    crystalline: np.ndarray
    in_bulk: np.ndarray

    def number(self, key: str) -> float:
        try:
            return float(self.meta[key])
        except (KeyError, ValueError):
            raise PlotInputError(f"{self.csv}: no number \"# {key} = ...\" line") from None

    @property
    def bulk_region_m(self) -> tuple[float, float, float, float]:
        try:
            x0, y0, x1, y1 = (float(v) for v in self.meta["bulk_region_m"].split(","))
        except (KeyError, ValueError):
            raise PlotInputError(f"{self.csv}: no \"# bulk_region_m = x0,y0,x1,y1\" line") from None
        return x0, y0, x1, y1


PILE_STRUCTURE_COLUMNS = ("id", "x_m", "y_m", "radius_m", "species", "psi6_abs", "psi6_arg_rad", "neighbours",
                          "contacts", "rattler", "crystalline", "in_bulk")


def read_pile_structure(path: str | Path) -> PileStructure:
    """The CSV of `hopper export structure`; PlotInputError naming it when malformed."""
    path = Path(path)
    meta, rows = {}, []
    try:
        with open(path) as f:
            lines = f.read().splitlines()
    except OSError as e:
        raise PlotInputError(f"{path}: unreadable ({e.strerror})") from None
    body = []
    for line in lines:
        if line.startswith("# "):
            k, eq, v = line[2:].partition(" = ")
            if eq:
                meta[k.strip()] = v.strip()
        elif line.strip():
            body.append(line)
    if not body or tuple(body[0].split(",")) != PILE_STRUCTURE_COLUMNS:
        raise PlotInputError(f"{path}: not a pile structure CSV (header {','.join(PILE_STRUCTURE_COLUMNS)})")
    try:
        rows = np.array([[float(v) for v in line.split(",")] for line in body[1:]], float).reshape(-1, len(PILE_STRUCTURE_COLUMNS))
    except ValueError as e:
        raise PlotInputError(f"{path}: a row is not {len(PILE_STRUCTURE_COLUMNS)} numbers ({e})") from None
    c = {n: rows[:, k] for k, n in enumerate(PILE_STRUCTURE_COLUMNS)}
    if len(rows) and (c["psi6_abs"].min() < 0 or c["psi6_abs"].max() > 1 + 1e-9):
        raise PlotInputError(f"{path}: psi6_abs outside [0, 1]")
    return PileStructure(csv=path, meta=meta, x_m=c["x_m"], y_m=c["y_m"], radius_m=c["radius_m"],
                         species=c["species"].astype(int), psi6_abs=c["psi6_abs"],
                         neighbours=c["neighbours"].astype(int), crystalline=c["crystalline"] > 0,
                         in_bulk=c["in_bulk"] > 0)


def pile_file(rf: ResultsFile) -> Path | None:
    """The settled pile of a fill or run folder: its pile.bin, else the pile it started from."""
    if (rf.dir / "pile.bin").is_file():
        return rf.dir / "pile.bin"
    src = (rf.results.get("fill") or {}).get("pile_from") or ""
    return Path(src) if src and Path(src).is_file() else None


def pile_structure(rf: ResultsFile) -> tuple[PileStructure | None, str]:
    """The pile's per-grain psi_6, measured by the C++ rules: `$HOPPER_EXE export structure
    DIR` (HOPPER_EXE: set by `hopper plot`) into a scratch folder, then read. (None, why)
    when the folder has no pile or no hopper executable is known; PlotInputError when the
    export fails (its message)."""
    if rf.pile_file_cache is not None:
        return rf.pile_file_cache
    if rf.hopper.kind != "hopper":
        return None, f"{rf.path}: a free scene has no pile"
    pile = pile_file(rf)
    if pile is None:
        src = (rf.results.get("fill") or {}).get("pile_from") or ""
        return None, (f"{rf.dir}: no pile.bin" + (f", and the pile it started from ({src}) is not there" if src else ""))
    exe = os.environ.get("HOPPER_EXE", "")
    if not exe or not os.access(exe, os.X_OK):
        return None, "psi_6 is measured by the hopper executable: run `hopper plot` (or set HOPPER_EXE)"
    with tempfile.TemporaryDirectory(prefix="hopper_psi6_") as tmp:
        cmd = [exe, "export", "structure", str(rf.dir), "--out", tmp, "--quiet"]
        if pile != rf.dir / "pile.bin":
            cmd += ["--pile", str(pile)]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            last = (p.stderr.strip().splitlines() or ["(no message)"])[-1]
            raise PlotInputError(f"{rf.dir}: `hopper export structure` failed (exit {p.returncode}): {last}")
        out = read_pile_structure(Path(tmp) / "pile_structure.csv")
    out.csv = pile  # the scratch CSV is gone: messages name the pile
    rf.pile_file_cache = (out, "")
    return out, ""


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




# --- many runs: sweeps, clogging studies, comparisons -------------------------------------
@dataclass
class SweepTable:
    """A sweep's table.json (study/sweep_table.cpp): one row per run, the JSON's keys as
    written except "dir" and "results", which are resolved Paths (see read_sweep_table)."""

    path: Path
    rows: list[dict]

    @property
    def dir(self) -> Path:
        return self.path.parent

    def beverloo_path(self) -> Path:
        return self.dir / "beverloo.json"


def _resolve_beside(table_dir: Path, written: str) -> Path:
    """A path of the table: relative to the table's folder when it is there, else as written
    (older sweeps wrote paths relative to where `hopper sweep` ran)."""
    p = Path(written)
    if p.is_absolute():
        return p
    beside = table_dir / p
    return beside if beside.exists() or not p.exists() else p


def read_sweep_table(path: str | Path) -> SweepTable:
    """SWEEP/table.json (or the sweep folder holding it)."""
    f = _file_in(path, "table.json")
    rows = read_json(f)
    if not isinstance(rows, list):
        raise PlotInputError(f"{f}: not a sweep table (a list of runs)")
    for k, r in enumerate(rows):
        if not isinstance(r, dict) or not isinstance(r.get("name"), str) or not isinstance(r.get("dir"), str):
            raise PlotInputError(f"{f}: row {k} needs \"name\" and \"dir\" (strings)")
        r["dir"] = _resolve_beside(f.parent, r["dir"])
        r["results"] = _resolve_beside(f.parent, r["results"]) if isinstance(r.get("results"), str) \
            else r["dir"] / "results.json"
    return SweepTable(path=f, rows=rows)


@dataclass(frozen=True)
class BeverlooFit:
    """One fit of beverloo.json: Q = C sqrt(g*) (D - k d_m)^{3/2} over the runs of one
    (engine, X_B, gamma) group that differ only in D (study/sweep_table.cpp)."""

    engine: str
    x_b: float
    size_ratio: float
    d_mm: float  # d_m, the mass-mean grain diameter k multiplies
    c: float
    c_err: float
    k: float
    k_err: float
    cov_c_k: float
    chi2: float
    ndf: int
    p_value: float | None
    points: int
    excluded: tuple[tuple[float, str], ...]  # (outlet_mm, reason)
    free_exponent: dict | None  # {n, n_err, k, k_err, converged} or None

    def matches(self, engine: str, x_b: float, size_ratio: float) -> bool:
        return self.engine == engine and abs(self.x_b - x_b) < 1e-9 and abs(self.size_ratio - size_ratio) < 1e-9


def _num(v) -> float:
    """A JSON number, or NaN for null."""
    return math.nan if v is None else float(v)


def read_beverloo(path: str | Path) -> list[BeverlooFit]:
    """SWEEP/beverloo.json (or the sweep folder holding it): {"fits": [...]}."""
    f = _file_in(path, "beverloo.json")
    j = read_json(f)
    fits = j.get("fits") if isinstance(j, dict) else None
    if not isinstance(fits, list):
        raise PlotInputError(f"{f}: not a Beverloo file (expected {{\"fits\": [...]}})")
    out = []
    for k, b in enumerate(fits):
        try:
            out.append(BeverlooFit(
                engine=str(b["engine"]), x_b=float(b["x_b"]), size_ratio=float(b["size_ratio"]),
                d_mm=float(b["d_mm"]), c=float(b["c"]), c_err=_num(b["c_err"]), k=float(b["k"]),
                k_err=_num(b["k_err"]), cov_c_k=_num(b["cov_c_k"]), chi2=float(b["chi2"]), ndf=int(b["ndf"]),
                p_value=None if b.get("p_value") is None else float(b["p_value"]), points=int(b["points"]),
                excluded=tuple((float(e["outlet_mm"]), str(e["reason"])) for e in b.get("excluded", [])),
                free_exponent=b.get("free_exponent")))
        except (KeyError, TypeError, ValueError, AttributeError) as e:
            raise PlotInputError(f"{f}: fits[{k}] lacks or mangles {e} (needs engine, x_b, size_ratio, d_mm, "
                                 "c, c_err, k, k_err, cov_c_k, chi2, ndf, points)") from None
    return out


def read_clogging_study(path: str | Path) -> dict:
    """STUDY/clogging_study.json (or the study folder holding it) of `hopper clog-study`:
    {"rows": [...], "fits": [...]}; each row gains "_root", the study folder (its runs'
    directories are STUDY/<name>)."""
    f = _file_in(path, "clogging_study.json")
    j = read_json(f)
    try:
        rows, fits = j["rows"], j.get("fits", [])
        for r in rows:
            float(r["d_over_dm"]), float(r["big_mass_fraction"]), str(r["engine"]), str(r["name"])
            r["_root"] = str(f.parent)
        if not isinstance(fits, list):
            raise TypeError("fits is not a list")
    except (KeyError, TypeError, ValueError) as e:
        raise PlotInputError(f"{f}: not a clogging study (rows need name, engine, big_mass_fraction, "
                             f"d_over_dm; missing or wrong: {e})") from None
    return {"rows": rows, "fits": fits}


VERDICTS = ("pass", "fail", "info")  # compare/metrics.cpp writes them "PASS", "FAIL", "info"


def read_verdict(path: str | Path) -> dict:
    """REPORT/verdict.json (or the report folder holding it) of `hopper compare --report`:
    {a, b, tolerances, verdict, overall_pass, counts: {pass, fail, info, settings}, differences,
    provenance, metrics, notes}, checked: each metric has a name and a verdict of VERDICTS (any
    case), and the counts add up (a metric with setting true counts as a setting, never judged)."""
    f = _file_in(path, "verdict.json")
    j = read_json(f)
    try:
        metrics, counts = j["metrics"], j["counts"]
        if not isinstance(j["overall_pass"], bool):
            raise TypeError("overall_pass is not true or false")
        tally = {v: 0 for v in VERDICTS}
        settings = 0
        for m in metrics:
            v = str(m["verdict"]).lower()
            if not isinstance(m["name"], str) or v not in VERDICTS:
                raise ValueError(f"metric {m.get('name')!r}: verdict {m.get('verdict')!r}")
            if m.get("setting", False):
                settings += 1
            else:
                tally[v] += 1
    except (KeyError, TypeError, ValueError) as e:
        raise PlotInputError(f"{f}: not a compare verdict (needs overall_pass, counts, metrics with name and "
                             f"verdict; missing or wrong: {e})") from None
    if {v: counts.get(v) for v in VERDICTS} != tally or counts.get("settings", 0) != settings:
        raise PlotInputError(f"{f}: counts {counts} do not match its {len(metrics)} metrics ({tally})")
    return j


def read_compare_plan(path: Path) -> dict:
    """The plot plan of `hopper compare --report` (compare/report.cpp, write_plot_plan)."""
    if not Path(path).is_file():
        raise PlotInputError(f"{path}: no such plan file")
    plan = read_json(path)
    if not isinstance(plan, dict) or "out_dir" not in plan:
        raise PlotInputError(f"{path}: not a compare plot plan (no \"out_dir\")")
    if not Path(plan["out_dir"]).is_dir():
        raise PlotInputError(f"{path}: out_dir {plan['out_dir']} is not a directory")
    for key in ("profiles", "fields", "sizes", "series"):
        if not isinstance(plan.get(key, []), list):
            raise PlotInputError(f"{path}: {key} must be a list")
    return plan


def read_compare_field(path: Path, nx: int, ny: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A field of the compare plan: A, B and A - B, each (ny, nx) float64, row iy = 0 at the bottom."""
    raw = np.fromfile(path, dtype="<f8")
    if raw.size != 3 * nx * ny:
        raise PlotInputError(f"{path}: {raw.size} values, expected 3 x {nx} x {ny}")
    a, b, d = (raw[k * nx * ny:(k + 1) * nx * ny].reshape(ny, nx) for k in range(3))
    return a, b, d


def read_tradeoff(folder: str | Path) -> list[dict]:
    """DIR/tradeoff.csv of `hopper tradeoff` (study/tradeoff.cpp): its rows, numbers as floats
    and "true"/"false" as booleans."""
    f = _file_in(folder, "tradeoff.csv")
    try:
        with open(f, newline="") as fh:
            rows = list(csv.DictReader(fh))
    except OSError as e:
        raise PlotInputError(f"{f}: unreadable ({e.strerror})") from None
    out = []
    for k, r in enumerate(rows):
        try:
            out.append({**r, "ok": r["ok"] == "true", "pareto": r["pareto"] == "true",
                        "informational": r.get("informational") == "true",
                        "wall_per_sim_s": _num(r["wall_per_sim_s"] or None), "flow_dev": _num(r["flow_dev"] or None),
                        "flow_dev_err": _num(r["flow_dev_err"] or None)})
        except (KeyError, ValueError) as e:
            raise PlotInputError(f"{f}: row {k + 2} lacks or mangles {e} (needs setting, ok, pareto, "
                                 "wall_per_sim_s, flow_dev, flow_dev_err)") from None
    return out
