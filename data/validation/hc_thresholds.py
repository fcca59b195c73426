"""Issue 20, point 4: how H_c depends on its threshold, and a measure that needs none, from the
committed full-fill runs at D = 30 mm (no simulation), as Markdown:

    /usr/bin/python3 data/validation/hc_thresholds.py > data/validation/hc_thresholds.md

H_c(t) is the rule of measure/columns.cpp (critical_height) applied to the time-averaged
profiles of columns E (the axis) and B (30 mm off it) in results.json: scanning down from the
top cell, the first height where |v_E - v_B| > t |v_E|, interpolated linearly with the cell
above; ">=" marks a crossing at the top cell (a lower bound). The runs' own H_c is t = 0.1.

The funnel depth H_f = integral over the column height of (v_E - v_B) / v_E dh (trapezoid over
the cell centres, from the lowest cell to the top; measure/columns.cpp's funnel_depth, which
results.json carries as columns.funnel_depth_mm since issue 20, recomputed here by the same
rule for older runs) needs no threshold: it is the height of a
pile that would be in complete funnel flow (B at rest) with the same velocity deficit, and it
is linear in the profiles, so noise averages out instead of crossing a threshold. For a
deficit decaying as d0 exp(-h / L), H_f = d0 L and H_c(t) = L ln(d0 / t): H_c moves by L
for every factor e in the threshold, while H_f does not move at all.

Two trajectories: X_B 0, 0.5 and 1 have two runs each with the default fill (hc_full or
runs/paper_D30, and fig5_full_D30). They start from the same pile (the same static packing to
16 digits: the same seed, poured by two builds of the engine), and a round-off difference
between the builds grows into another trajectory of the flow: their scatter is the flow's
own, a lower bound on the pile-to-pile scatter. Their mean and half-difference (the standard
error of a mean of two) are the last rows.
"""
import json
import math
from pathlib import Path

HERE = Path(__file__).resolve().parent
THRESHOLDS = (0.05, 0.1, 0.15, 0.2, 0.3)
RUNS = [  # (protocol, X_B, pile, run dir)
    ("batches", 0.0, "a", HERE / "hc_full/big_mass_fraction-0"),
    ("batches", 0.0, "b", HERE / "fig5_full_D30/big_mass_fraction-0"),
    ("batches", 0.2, "a", HERE / "hc_full/big_mass_fraction-0.2"),
    ("batches", 0.5, "a", HERE.parent / "runs/paper_D30"),
    ("batches", 0.5, "b", HERE / "fig5_full_D30/big_mass_fraction-0.5"),
    ("batches", 0.8, "a", HERE / "hc_full/big_mass_fraction-0.8"),
    ("batches", 1.0, "a", HERE / "hc_full/big_mass_fraction-1"),
    ("batches", 1.0, "b", HERE / "fig5_full_D30/big_mass_fraction-1"),
    ("frictionless", 0.0, "a", HERE.parent / "structure/flow_frictionless_D30/big_mass_fraction-0"),
    ("frictionless", 0.5, "a", HERE.parent / "structure/flow_frictionless_D30/big_mass_fraction-0.5"),
    ("frictionless", 1.0, "a", HERE.parent / "structure/flow_frictionless_D30/big_mass_fraction-1"),
]


def profiles(run: Path):
    c = json.loads((run / "results.json").read_text())["measurements"]["columns"]
    e, b = c["profiles"]["vy_E"], c["profiles"]["vy_B"]
    return c, e["x"], e["mean"], b["mean"]


def critical_height(h, ve, vb, t):
    """(height, at_top) as measure/columns.cpp's critical_height."""
    have_above, h_above, g_above = False, 0.0, 0.0
    for j in range(len(h) - 1, -1, -1):
        if ve[j] is None or vb[j] is None:
            continue
        g = abs(ve[j] - vb[j]) - t * abs(ve[j])
        if g > 0:
            if not have_above:
                return h[j], True
            return h[j] + (h_above - h[j]) * g / (g - g_above), False
        have_above, h_above, g_above = True, h[j], g
    return (0.0 if have_above else float("nan")), False


def funnel_depth(h, ve, vb):
    """measure/columns.cpp's funnel_depth: NaN with fewer than two usable cells."""
    pts = [(x, (e - b) / e) for x, e, b in zip(h, ve, vb) if e is not None and b is not None and e != 0]
    if len(pts) < 2:
        return float("nan")
    return sum(0.5 * (d0 + d1) * (x1 - x0) for (x0, d0), (x1, d1) in zip(pts, pts[1:]))


def fmt_hc(v):
    hc, top = v
    return f">= {hc:.0f}" if top else f"{hc:.0f}"


def main():
    print("| protocol | X_B | run | H_c (mm) at t = " + " / ".join(f"{t:g}" for t in THRESHOLDS)
          + " | the run's H_c (t 0.1, block error) | H_f funnel depth (mm) |")
    print("| --- | --- | --- | --- | --- | --- |")
    table = {}
    for proto, xb, pile, run in RUNS:
        if not (run / "results.json").is_file():
            print(f"<!-- {run} missing -->")
            continue
        c, h, ve, vb = profiles(run)
        hcs = [critical_height(h, ve, vb, t) for t in THRESHOLDS]
        # The observer's value (measure/columns.cpp) where the run has it; runs made before
        # it existed get the same rule here from their profiles.
        hf = c["values"].get("funnel_depth_mm")
        hf_err = c["values"].get("funnel_depth_err_mm")
        hf = funnel_depth(h, ve, vb) if hf is None else hf
        own, own_e = c["values"]["critical_height_mm"], c["values"]["critical_height_err_mm"]
        table.setdefault((proto, xb), []).append((hcs, hf, own_e))
        own_s = f"{own:.1f} +- {own_e:.1f}" if own_e is not None and math.isfinite(own_e) else f"{own:.1f}"
        hf_s = f"{hf:.1f} +- {hf_err:.1f}" if hf_err is not None and math.isfinite(hf_err) else f"{hf:.1f}"
        print(f"| {proto} | {xb:g} | {pile} | {' / '.join(fmt_hc(v) for v in hcs)} | {own_s} | {hf_s} |")
    print()
    print("Two trajectories of one pile: the mean, and the error by the rule of docs/physics.md §6.11 where the runs")
    print("carry block errors (H_c at t = 0.1: max(half their difference, mean block error / sqrt 2)), else half")
    print("their difference (one degree of freedom). \">=\": a lower bound in either run, the larger one.\n")
    print("| protocol | X_B | H_c at t = " + " / ".join(f"{t:g}" for t in THRESHOLDS) + " | H_f (mm) |")
    print("| --- | --- | --- | --- |")
    pair_hf = []
    for (proto, xb), rows in table.items():
        if len(rows) != 2:
            continue
        cells = []
        for k, t in enumerate(THRESHOLDS):
            (a, ta), (b, tb) = rows[0][0][k], rows[1][0][k]
            if ta or tb:
                cells.append(f">= {max(a, b):.0f}")
                continue
            err = 0.5 * abs(a - b)
            if t == 0.1:
                blocks = [e for e in (rows[0][2], rows[1][2]) if e is not None and math.isfinite(e)]
                if blocks:
                    err = max(err, sum(blocks) / len(blocks) / math.sqrt(2))
            cells.append(f"{0.5 * (a + b):.0f} +- {err:.0f}")
        a, b = rows[0][1], rows[1][1]
        pair_hf.append(a - b)
        print(f"| {proto} | {xb:g} | {' / '.join(cells)} | {0.5 * (a + b):.1f} +- {0.5 * abs(a - b):.1f} |")
    if pair_hf:
        # One run's H_f scatter from every pair together (var of a difference = 2 var):
        # more degrees of freedom than any one pair's half-difference.
        s_run = math.sqrt(sum(d * d / 2 for d in pair_hf) / len(pair_hf))
        print(f"\nH_f, the pairs pooled: one run's scatter {s_run:.1f} mm ({len(pair_hf)} pairs), "
              f"so a mean of two carries {s_run / math.sqrt(2):.1f} mm.")


if __name__ == "__main__":
    main()
