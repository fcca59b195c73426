"""The paper's only absolute numbers, its velocity labels (Fig. 5, D = 30 mm), beside ours at
the paper's full fill (issue 18, point 1), as Markdown:

    /usr/bin/python3 data/validation/paper_velocities.py > data/validation/paper_velocities.md

Reads the committed full-fill runs at D = 30 mm (hc_full/*: X_B 0, 0.2, 0.8, 1; runs/paper_D30:
X_B 0.5). No simulation. Our far-field speed is |v_y| of the five 5 mm columns A..E (40 to 0 mm
from the axis) averaged over heights 100-150 mm above the outlet (the top of the columns, in
the mass-flow region of this pile); its error is the mean of the cells' standard errors (cells
of one run are correlated: not divided by sqrt(n)).

What the labels imply, by mass conservation (2D, Q in small-grain masses per second, mass per
area = rho T phi and m_S = rho T pi r_S^2, whatever the mixture):
    far field:  Q = phi W v / (pi r_S^2)             W = 100 mm, v = the far-field label
    key area:   Q = phi v_n pi r / (pi r_S^2)        r = D/2 = 15 mm, v_n = 0.06 m/s
with phi our own measured packing (bulk for the far field, key area for the key area): with the
paper's static 0.83-0.87 instead the implied Q would be 2-7 % larger.
"""
import json
import math
from pathlib import Path

HERE = Path(__file__).resolve().parent
RUNS = [(0.0, HERE / "hc_full/big_mass_fraction-0"), (0.2, HERE / "hc_full/big_mass_fraction-0.2"),
        (0.5, HERE.parent / "runs/paper_D30"), (0.8, HERE / "hc_full/big_mass_fraction-0.8"),
        (1.0, HERE / "hc_full/big_mass_fraction-1")]
# Fig. 5's labels (m/s): far from the outlet 0.03 (X_B 0 and 1) and 0.045 (X_B 0.5); key area
# 0.06; stagnant zones 0.015. The paper labels no map for X_B 0.2 or 0.8.
PAPER_FAR = {0.0: 0.03, 0.5: 0.045, 1.0: 0.03}
PAPER_KEY_VN = 0.06
W_M, R_OUT_M, R_S_M = 0.100, 0.015, 0.001
FAR_FROM_MM = 100.0


def far_field(columns, lo_mm=FAR_FROM_MM, hi_mm=math.inf):
    """(mean |v_y|, mean cell error) of the columns A..E over heights [lo_mm, hi_mm]."""
    vals, errs = [], []
    for name in ("vy_A", "vy_B", "vy_C", "vy_D", "vy_E"):
        p = columns["profiles"][name]
        for h, v, e in zip(p["x"], p["mean"], p["stderr"]):
            if lo_mm <= h <= hi_mm and v is not None:
                vals.append(abs(v)), errs.append(e)
    return sum(vals) / len(vals), sum(errs) / len(errs)


def q_far(phi, v):
    return phi * W_M * v / (math.pi * R_S_M**2)


def q_key(phi, vn):
    return phi * vn * math.pi * R_OUT_M / (math.pi * R_S_M**2)


def main():
    print("| X_B | far-field v (m/s): ours | paper | ours / paper | key-area v_n (m/s): ours | paper | ours / paper "
          "| Q (m_S/s): ours | Q from ours by mass conservation (far field / key area) | Q the paper's labels imply "
          "(far field / key area) | ours / implied |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for xb, run in RUNS:
        m = json.loads((run / "results.json").read_text())["measurements"]
        v, v_err = far_field(m["columns"])
        vn, vn_err = (m["key_area"]["estimates"]["normal_velocity"][k] for k in ("mean", "stderr"))
        phi_key = m["key_area"]["estimates"]["packing_fraction"]["mean"]
        phi_bulk = m["bulk_packing"]["values"]["packing_fraction"]
        q, q_err = (m["outlet_flow"]["estimates"]["flow_rate"][k] for k in ("mean", "stderr"))
        pf = PAPER_FAR.get(xb)
        far_paper = f"{pf:g}" if pf else "-"
        far_ratio = f"{v / pf:.1f}" if pf else "-"
        implied = f"{q_far(phi_bulk, pf):.0f} / {q_key(phi_key, PAPER_KEY_VN):.0f}" if pf else \
            f"- / {q_key(phi_key, PAPER_KEY_VN):.0f}"
        ratio = f"{q / q_far(phi_bulk, pf):.1f} / {q / q_key(phi_key, PAPER_KEY_VN):.1f}" if pf else \
            f"- / {q / q_key(phi_key, PAPER_KEY_VN):.1f}"
        print(f"| {xb:g} | {v:.3f} +- {v_err:.3f} | {far_paper} | {far_ratio} | {vn:.3f} +- {vn_err:.3f} | "
              f"{PAPER_KEY_VN:g} | {vn / PAPER_KEY_VN:.1f} | {q:.0f} +- {q_err:.0f} | "
              f"{q_far(phi_bulk, v):.0f} / {q_key(phi_key, vn):.0f} | {implied} | {ratio} |")


if __name__ == "__main__":
    main()
