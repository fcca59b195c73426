"""The campaign's numbers beside the paper's (SPEC 8), as Markdown: data/validation/summary.md.

    /usr/bin/python3 data/validation/summarize.py out/validation > data/validation/summary.md

Reads OUT/table.json, OUT/beverloo.json and every run's results.json (for the error bars
the table leaves out). REPORT.md quotes these tables and says what they mean.
"""
import json
import math
import sys
from pathlib import Path

PAPER_K = {0.0: 1.43, 0.5: 1.90, 1.0: 1.95}
PAPER_STATIC = {0.0: 0.87, 0.5: 0.83, 1.0: 0.87}
PAPER_KEY_PHI = {0.0: 0.80, 0.5: 0.78, 1.0: 0.80}


def est(r, m, k):
    e = r["measurements"].get(m, {}).get("estimates", {}).get(k)
    return (e["mean"], e["stderr"]) if e and e.get("mean") is not None else (math.nan, math.nan)


def main(out: Path) -> None:
    table = json.loads((out / "table.json").read_text())
    fits = json.loads((out / "beverloo.json").read_text())["fits"]
    runs = {}
    for row in table:
        if row["ok"]:
            runs[row["name"]] = (row, json.loads(Path(row["results"]).read_text()))
    print("## Beverloo fits (Q = C sqrt(g) (D - k d_m)^1.5, weighted least squares on Q^(2/3))\n")
    print("| X_B | d_m (mm) | k (ours) | k (paper) | C (ours, m_S/s / (sqrt(m/s^2) m^1.5)) | chi2/ndf | p | "
          "free exponent n | points | excluded |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for f in sorted(fits, key=lambda f: f["x_b"]):
        fe = f.get("free_exponent") or {}
        n = f"{fe['n']:.2f} +- {fe['n_err']:.2f}" if fe else "-"
        ex = ", ".join(f"{e['outlet_mm']:g} mm ({e['reason']})" for e in f["excluded"]) or "-"
        pk = PAPER_K.get(f["x_b"])
        print(f"| {f['x_b']:g} | {f['d_mm']:.2f} | {f['k']:.2f} +- {f['k_err']:.2f} | {pk if pk else '-'} | "
              f"{f['c']:.4g} +- {f['c_err']:.2g} | {f['chi2']:.1f}/{f['ndf']} | {f['p_value']:.2g} | {n} | "
              f"{f['points']} | {ex} |")
    print("\n## Flow rate against X_B (outlet flow, m_S/s)\n")
    xbs = sorted({row["big_mass_fraction"] for row, _ in runs.values()})
    ds = sorted({row["outlet_mm"] for row, _ in runs.values() if not row["name"].startswith("hc_")})
    print("| D (mm) | " + " | ".join(f"X_B {x:g}" for x in xbs) + " |")
    print("| --- |" + " --- |" * len(xbs))
    for d in ds:
        cells = []
        for x in xbs:
            m = [row for row, _ in runs.values() if row["outlet_mm"] == d and row["big_mass_fraction"] == x
                 and not row["name"].startswith("hc_")]
            if not m:
                cells.append("-")
                continue
            row = m[0]
            tag = " (clogged)" if row["clogged"] else "" if row["steady"] else " (not steady)"
            cells.append(f"{row['flow_mS_per_s']:.0f} +- {row['flow_err']:.0f}{tag}")
        print(f"| {d:g} | " + " | ".join(cells) + " |")
    print("\n## Packing fractions and the key area (D = 30 mm unless stated)\n")
    print("| X_B | static (pile) | paper static | key-area phi | paper key phi | key-area v_n (m/s) | "
          "key-area Q / outlet Q | H_c (mm, 100 mm columns) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for x in xbs:
        m = [(row, r) for row, r in runs.values() if row["outlet_mm"] == 30 and row["big_mass_fraction"] == x
             and not row["name"].startswith("hc_")]
        if not m:
            continue
        row, r = m[0]
        bp = r["measurements"]["bulk_packing"]["values"]
        phi, phi_e = est(r, "key_area", "packing_fraction")
        vn, vn_e = est(r, "key_area", "normal_velocity")
        kq, kq_e = est(r, "key_area", "flow_rate")
        q, q_e = est(r, "outlet_flow", "flow_rate")
        hc = "-"
        h = [(rw, rr) for rw, rr in runs.values() if rw["name"].startswith("hc_") and rw["big_mass_fraction"] == x]
        if h:
            cv = h[0][1]["measurements"]["columns"]
            top = cv.get("extra", {}).get("critical_height_at_top")
            # A lower bound has no error bar (its "+- 0" read as exact: issue 23).
            hc = f">= {cv['values']['critical_height_mm']:.0f} (at the top: lower bound)" if top else \
                f"{cv['values']['critical_height_mm']:.0f} +- {cv['values']['critical_height_err_mm']:.0f}"
        ps, pk = PAPER_STATIC.get(x, "-"), PAPER_KEY_PHI.get(x, "-")
        print(f"| {x:g} | {bp['packing_fraction']:.3f} +- {bp['packing_fraction_err']:.3f} | {ps} | "
              f"{phi:.3f} +- {phi_e:.3f} | {pk} | {vn:.4f} +- {vn_e:.4f} | {kq / q:.3f} +- "
              f"{kq / q * math.hypot(kq_e / kq, q_e / q):.3f} | {hc} |")
    wall = sum(row["wall_s"] for row, _ in runs.values())
    print(f"\nRuns: {len(runs)} finished; their wall time summed {wall / 3600:.2f} h (processes, two at a time).")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
