"""Issue 18, points 1, 2 (the velocity-field convention) and 4 (the force arch), read from the
committed full-fill runs at D = 30 mm with fields (fig5_full_D30: X_B 0 / 0.5 / 1, one pile
each) and the gravity hypothesis (gravity_tenth_D30: g / 10, X_B 0.5), as Markdown:

    /usr/bin/python3 data/validation/paper_maps.py > data/validation/paper_maps.md

No simulation. From each run's fields.bin (2 mm cells, time-averaged over the measured window;
the velocity of a cell is the grain-area-weighted mean of the grains' velocities in it,
measure/fields.cpp):
- far field: cells with |x - W/2| <= 42.5 mm (the columns A..E and their mirrors) and 100-150 mm
  above the baffles (the top of the paper's columns), each convention averaged over those cells:
  * "grain": |<v>| per cell, ours (a grain's velocity, voids do not count);
  * "area": phi |<v>| per cell, voids counted as velocity 0 (a momentum density over the whole
    cell, what a continuum field divided by the cell's area instead of the grains' gives);
- the key area: the run's key_area.normal_velocity (paper Eq. 5, grain by grain) and the same
  two conventions on the cells whose centres lie in the half annulus;
- the stagnant zones: the top of the 0.015 m/s contour beside each wall, as the height above
  Hb of the highest cell slower than 0.015 m/s in the column of cells 2 mm from the wall, up
  to 150 mm (mean of the two walls; an isolated slow cell would count);
- the force arch (Fig. 2): on the axis (the column of cells at x = W/2), the height above Hb
  where the mean grain-grain contact force first reaches 10, 35 and 50 m_S g* going up from the
  outlet, and the mean radius of the 35 and 50 contours over the upper half plane (cells whose
  force crosses the level between the outlet centre and 2.5 D, by ray from (W/2, Hb) at
  5 deg steps, 20-160 deg). The resolution is one cell, 2 mm; one pile per mixture, so no
  realisation scatter: a difference of one cell is not a difference.
"""
import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent / "scripts"))
from hopperplot import readers  # noqa: E402

SQRT10 = math.sqrt(10.0)
RUNS = [("0", HERE / "fig5_full_D30/big_mass_fraction-0"), ("0.5", HERE / "fig5_full_D30/big_mass_fraction-0.5"),
        ("1", HERE / "fig5_full_D30/big_mass_fraction-1"), ("0.5, g / 10", HERE / "gravity_tenth_D30/outlet_mm-30")]
PAPER_FAR = {"0": 0.03, "0.5": 0.045, "1": 0.03, "0.5, g / 10": 0.045}
PAPER_KEY, PAPER_STAGNANT = 0.06, 0.015
FAR_HALF_WIDTH_MM, FAR_FROM_MM, FAR_TO_MM = 42.5, 100.0, 150.0


def load(run: Path):
    rf = readers.read_results(run)
    f, why = readers.read_fields(rf)
    if f is None:
        raise SystemExit(f"{run}: {why}")
    return rf, f


def grid(rf, f):
    xc, yc = f.centres_mm()
    h = rf.hopper
    w, hb = h.width_m * 1e3, h.baffle_height_m * 1e3
    X, Y = np.meshgrid(xc - 0.5 * w, yc - hb)
    return X, Y, w, hb


def speeds(f):
    v = np.hypot(f.arrays["vx_m_s"], f.arrays["vy_m_s"])
    return v, f.arrays["packing_fraction"] * v


def far_field(rf, f):
    X, Y, _, _ = grid(rf, f)
    sel = (np.abs(X) <= FAR_HALF_WIDTH_MM) & (Y >= FAR_FROM_MM) & (Y <= FAR_TO_MM)
    v, va = speeds(f)
    ok = sel & np.isfinite(v)
    return float(v[ok].mean()), float(va[ok].mean()), float(f.arrays["packing_fraction"][ok].mean())


def key_cells(rf, f):
    X, Y, _, _ = grid(rf, f)
    h = rf.hopper
    r_in, sig = h.key_inner_radius_m * 1e3, h.key_width_m * 1e3
    r = np.hypot(X, Y)
    sel = (Y > 0) & (r >= r_in) & (r <= r_in + sig)
    v, va = speeds(f)
    ok = sel & np.isfinite(v)
    return float(v[ok].mean()), float(va[ok].mean())


def stagnant_top(rf, f):
    """Height above Hb of the highest cell slower than 0.015 m/s, 2 mm from each wall, up to
    150 mm (mean of the two walls)."""
    X, Y, w, _ = grid(rf, f)
    v, _ = speeds(f)
    tops = []
    for col in (int(np.argmin(np.abs(X[0] + 0.5 * w - 2.0))), int(np.argmin(np.abs(X[0] - 0.5 * w + 2.0)))):
        rows = [i for i in range(f.ny) if 0 < Y[i, col] <= FAR_TO_MM and np.isfinite(v[i, col])]
        slow = [Y[i, col] for i in rows if v[i, col] < PAPER_STAGNANT]
        tops.append(max(slow) if slow else float("nan"))
    return float(np.mean(tops))


def axis_heights(rf, f, levels):
    X, Y, _, _ = grid(rf, f)
    F = f.arrays["force_mS_gstar"]
    col = int(np.argmin(np.abs(X[0])))
    out = []
    for lv in levels:
        ys = [Y[i, col] for i in range(f.ny) if Y[i, col] > 0 and np.isfinite(F[i, col]) and F[i, col] >= lv]
        out.append(min(ys) if ys else float("nan"))
    return out


def contour_radius(rf, f, level):
    """Mean over rays (20-160 deg) of the first distance from the outlet centre where the force
    reaches `level` (nearest cell), within 2.5 D."""
    X, Y, _, _ = grid(rf, f)
    F = f.arrays["force_mS_gstar"]
    xc, yc = X[0], Y[:, 0]
    d_mm = rf.hopper.outlet_m * 1e3
    radii = []
    for th in np.radians(np.arange(20, 161, 5)):
        for s in np.arange(0.5, 2.5 * d_mm, 0.5):
            x, y = s * math.cos(th), s * math.sin(th)
            i, j = int(np.argmin(np.abs(yc - y))), int(np.argmin(np.abs(xc - x)))
            if np.isfinite(F[i, j]) and F[i, j] >= level:
                radii.append(s)
                break
    return float(np.mean(radii)) if radii else float("nan"), len(radii)


def est(m, name, key):
    e = m[name]["estimates"][key]
    return e["mean"], e["stderr"]


def main():
    rows = []
    for label, run in RUNS:
        if not (run / "results.json").is_file():
            print(f"<!-- {run} missing: row left out -->")
            continue
        rf, f = load(run)
        m = rf.results["measurements"]
        rows.append((label, rf, f, m))

    print("### Velocities by convention (m/s), beside Fig. 5's labels\n")
    print("| X_B | far field: grain (ours) | far field: area (voids as 0) | paper | grain / paper "
          "| key area v_n (Eq. 5) | key-area cells: grain / area | paper | v_n / paper "
          "| stagnant 0.015 contour top at the walls (mm above Hb) | Q (m_S/s) | pile packing |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for label, rf, f, m in rows:
        vg, va, _ = far_field(rf, f)
        kg, ka = key_cells(rf, f)
        vn, vn_e = est(m, "key_area", "normal_velocity")
        q, q_e = est(m, "outlet_flow", "flow_rate")
        pile = m.get("bulk_packing", {}).get("values", {}).get("pile_packing_fraction")
        pile = m.get("bulk_packing", {}).get("values", {}).get("packing_fraction") if pile is None else pile
        pf = PAPER_FAR[label]
        print(f"| {label} | {vg:.3f} | {va:.3f} | {pf:g} | {vg / pf:.2f} | {vn:.3f} +- {vn_e:.3f} | {kg:.3f} / {ka:.3f} "
              f"| {PAPER_KEY:g} | {vn / PAPER_KEY:.2f} | {stagnant_top(rf, f):.0f} | {q:.0f} +- {q_e:.0f} | "
              f"{pile:.3f} |")
    print()
    print("### The force arch (Fig. 2): mean grain-grain contact force per grain / (m_S g*)\n")
    print("| X_B | on the axis: first height above Hb reaching 10 / 35 / 50 (mm) | mean radius of the 35 contour "
          "(mm, rays) | of the 50 contour | key area (mm) | dense bulk 10th / 50th / 90th percentile |")
    print("| --- | --- | --- | --- | --- | --- |")
    for label, rf, f, m in rows:
        if "g / 10" in label:
            continue
        a10, a35, a50 = axis_heights(rf, f, (10.0, 35.0, 50.0))
        r35, n35 = contour_radius(rf, f, 35.0)
        r50, n50 = contour_radius(rf, f, 50.0)
        h = rf.hopper
        r_in, sig = h.key_inner_radius_m * 1e3, h.key_width_m * 1e3
        X, Y, _, _ = grid(rf, f)
        F, phi = f.arrays["force_mS_gstar"], f.arrays["packing_fraction"]
        dense = (phi > 0.75) & (Y > 2) & (Y < 1.2 * h.width_m * 1e3) & np.isfinite(F)
        p10, p50, p90 = np.percentile(F[dense], [10, 50, 90])
        print(f"| {label} | {a10:.0f} / {a35:.0f} / {a50:.0f} | {r35:.1f} ({n35} rays) | {r50:.1f} ({n50} rays) "
              f"| {r_in:.0f}-{r_in + sig:.0f} | {p10:.0f} / {p50:.0f} / {p90:.0f} |")


if __name__ == "__main__":
    main()
