"""Hand-made results (schema 2) with key_area, fields, columns of known shapes, for
tests/plot/test_plot.sh: `hopper plot` is tested against the results contract
(/work/shared/schema.md) before and apart from the observers that write it.

    python3 make_fake_results.py DIR [--outlet-mm D] [--xb X] [--gamma G] [--engine dem|box2d]
        [--clogged] [--no-fields] [--c C] [--k K]

The hopper is the default scene's (W 40 mm, H 120 mm, Hb 10 mm). The flow rate follows
Beverloo's law exactly, Q = C sqrt(g*) (D - k d_m)^{3/2} with the given C and k (d_m the
mass-mean diameter), with a 1 % standard error, so a fit over a sweep of these must give
back C and k; a clogged run has Q = 5 (off the law: a fit that kept it would miss k).
Fields: a sink flow into the outlet centre, a force that grows with depth and vanishes
near the outlet (arch-shaped contours), a packing fraction lower near the outlet; no
grains below the baffles outside the outlet (NaN).
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

W_MM, H_MM, HB_MM, D_S_MM, CELL_MM = 40.0, 120.0, 10.0, 2.0, 1.0
G, TILT_DEG, SAMPLE_S, TRANSIENT_S = 9.81, 18.0, 0.01, 0.5
SECTORS, N_SAMPLES = 9, 50
ARRAYS = ["packing_fraction", "vx_m_s", "vy_m_s", "force_mS_gstar", "packing_fraction_stderr", "vy_m_s_stderr"]


def resolved_toml(d_mm: float, x_b: float, gamma: float) -> str:
    return f"""[scene]
kind = "hopper"
seed = 1
[hopper]
width_mm = {W_MM}
height_mm = {H_MM}
thickness_mm = 2.0
baffle_height_mm = {HB_MM}
outlet_mm = {d_mm}
[grains]
small_diameter_mm = {D_S_MM}
size_ratio = {gamma}
big_mass_fraction = {x_b}
density_kg_m3 = 7800.0
[gravity]
g_m_s2 = {G}
tilt_deg = {TILT_DEG}
[run]
transient_s = {TRANSIENT_S}
duration_s = 0.5
sample_interval_s = {SAMPLE_S}
"""


def beverloo_q(d_mm: float, x_b: float, gamma: float, c: float, k: float) -> float:
    d_m = (x_b * gamma + (1 - x_b)) * D_S_MM / 1e3
    g_star = G * math.sin(math.radians(TILT_DEG))
    return c * math.sqrt(g_star) * (d_mm / 1e3 - k * d_m) ** 1.5


def estimate(mean: float, err: float, unit: str) -> dict:
    return {"mean": mean, "stderr": err, "unit": unit, "blocks": 10, "first_half": mean, "second_half": mean,
            "steady": True}


def fields(d_mm: float) -> np.ndarray:
    nx, ny = int(W_MM / CELL_MM), int(H_MM / CELL_MM)
    x = (np.arange(nx) + 0.5) * CELL_MM
    y = (np.arange(ny) + 0.5) * CELL_MM
    X, Y = np.meshgrid(x, y)  # (ny, nx)
    dx, dy = X - W_MM / 2, Y - HB_MM
    r = np.hypot(dx, dy) + 1e-9
    pile = (Y > HB_MM) & (Y < 100.0)
    jet = (Y <= HB_MM) & (np.abs(dx) < d_mm / 2)
    speed = 0.25 * np.minimum(1.0, (d_mm / 2 / r)) ** 1.5  # sink flow, 0.25 m/s at the outlet
    vx, vy = -speed * dx / r, -speed * dy / r
    vx[jet], vy[jet] = 0.0, -0.3
    phi = np.where(pile, 0.83 - 0.2 * np.exp(-(r / d_mm) ** 2), 0.0)
    phi[jet] = 0.3
    force = (100.0 - Y) * 0.8 * (1 - np.exp(-(r / (0.9 * d_mm)) ** 2))
    empty = ~(pile | jet)
    for a in (vx, vy, force):
        a[empty] = np.nan
    force[jet] = np.nan
    out = np.stack([phi, vx, vy, force, np.full_like(phi, 0.01), np.full_like(phi, 0.002)])
    assert out.shape == (len(ARRAYS), ny, nx)
    return out


def columns() -> dict:
    heights = list(np.arange(2.5, 150.0, 5.0))
    h = np.array(heights)
    hc = 60.0
    prof = {}
    for k, (name, dist) in enumerate(zip("ABCDE", (40.0, 30.0, 20.0, 10.0, 0.0))):
        # Uniform -0.02 m/s above H_c (mass flow); below it, faster near the axis, slower near the walls.
        funnel = np.clip((hc - h) / hc, 0, None)
        vy = -0.02 - 0.1 * funnel ** 2 * (1 - dist / 25.0)
        prof[f"vy_{name}"] = {"x_name": "height", "x_unit": "mm", "unit": "m/s", "x": heights, "mean": list(vy),
                              "stderr": [0.002] * len(heights)}
    return {"estimates": {}, "values": {"critical_height_mm": hc, "critical_height_err_mm": 5.0}, "profiles": prof,
            "series": {}, "extra": {"centres_mm_from_axis": [40, 30, 20, 10, 0], "width_mm": 5.0, "cell_mm": 5.0,
                                    "threshold": 0.1, "skipped": []}}


def key_area(q: float) -> dict:
    theta = [(k + 0.5) * 180.0 / SECTORS for k in range(SECTORS)]
    s = np.sin(np.radians(theta))
    vn = (0.05 + 0.1 * s) * math.sqrt(q / 500.0)  # faster through wider outlets
    phi = 0.78 - 0.05 * np.cos(np.radians(theta)) ** 2
    qs = q * vn * phi / np.sum(vn * phi)  # the sectors sum to Q
    prof = lambda mean, err, unit: {"x_name": "theta", "x_unit": "deg", "unit": unit, "x": theta,  # noqa: E731
                                    "mean": list(mean), "stderr": [err] * SECTORS}
    return {"estimates": {"packing_fraction": estimate(0.77, 0.005, ""),
                          "normal_velocity": estimate(float(np.mean(vn)), 0.002, "m/s"),
                          "flow_rate": estimate(q, 0.01 * q, "m_S/s")},
            "values": {},
            "profiles": {"normal_velocity": prof(vn, 0.004, "m/s"), "packing_fraction": prof(phi, 0.01, ""),
                         "flow_rate": prof(qs, 0.02 * q / SECTORS, "m_S/s")},
            "series": {"flow_rate": {"unit": "m_S/s", "values": [q * (1 + 0.05 * math.sin(k)) for k in range(N_SAMPLES)]}},
            "extra": {"centre_mm": [W_MM / 2, HB_MM], "r_in_mm": 7.0, "r_out_mm": 11.0, "sectors": SECTORS}}


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("dir")
    p.add_argument("--outlet-mm", type=float, default=14.0)
    p.add_argument("--xb", type=float, default=0.5)
    p.add_argument("--gamma", type=float, default=1.2)
    p.add_argument("--engine", default="dem")
    p.add_argument("--clogged", action="store_true")
    p.add_argument("--no-fields", action="store_true")
    p.add_argument("--c", type=float, default=2.6e5)
    p.add_argument("--k", type=float, default=1.5)
    a = p.parse_args()
    d = Path(a.dir)
    d.mkdir(parents=True, exist_ok=True)
    q = 5.0 if a.clogged else beverloo_q(a.outlet_mm, a.xb, a.gamma, a.c, a.k)
    t_s = [TRANSIENT_S + SAMPLE_S * (k + 1) for k in range(N_SAMPLES)]
    meas = {
        "outlet_flow": {"estimates": {"flow_rate": estimate(q, 0.01 * q, "m_S/s")},
                        "values": {"flow_rate_kg_per_s": q * 4.9e-5, "mass_out_kg": 1.0, "clogged": int(a.clogged)},
                        "profiles": {}, "series": {"flow_rate": {"unit": "m_S/s", "values": [
                            q * (1 + 0.1 * math.cos(0.7 * k)) for k in range(N_SAMPLES)]}}, "extra": {}},
        "key_area": key_area(q),
        "columns": columns(),
    }
    if not a.no_fields:
        grids = fields(a.outlet_mm)
        grids.astype("<f8").tofile(d / "fields.bin")
        meas["fields"] = {"estimates": {}, "values": {}, "profiles": {}, "series": {},
                          "extra": {"file": "fields.bin", "nx": grids.shape[2], "ny": grids.shape[1], "x0_mm": 0.0,
                                    "y0_mm": 0.0, "cell_mm": CELL_MM, "arrays": ARRAYS, "samples": N_SAMPLES,
                                    "force_definition": "sum of contact force magnitudes / (m_S g*)"}}
    results = {"schema": "hopper-results", "schema_version": 2, "engine": a.engine, "version": "fake", "git": "fake",
               "seed": 1, "threads": 1,
               "scene": {"source": "fake", "kind": "hopper", "sha256": "0" * 64, "fill_hash": "0",
                         "resolved_toml": resolved_toml(a.outlet_mm, a.xb, a.gamma)},
               "derived": {}, "grains": 800, "fill": {"pile_top_mm": 100.0}, "t_s": t_s, "measurements": meas,
               "timing": {}, "snapshots": []}
    (d / "results.json").write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
