#!/usr/bin/env python3
"""The table of the pile-structure study (data/structure/run_study.sh): per pile (a folder
<protocol>_xb<X_B> holding the fill.json of `hopper fill`), the bulk packing of docs/physics.md
§6.3 and the structure observer's pile values (§6.10), beside the paper's static packings.

    /usr/bin/python3 data/structure/summarize.py data/structure > data/structure/table.md
"""
import json
import pathlib
import sys

PAPER = {0.0: 0.87, 0.5: 0.83, 1.0: 0.87}  # the paper's static packings (physics.md §8)
root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "data/structure")
rows = []
for f in sorted(root.glob("*/fill.json")):
    j = json.loads(f.read_text())
    protocol, _, xb = f.parent.name.rpartition("_xb")
    m = j["measurements"]
    st = m.get("structure", {}).get("values", {})
    if not st:
        sys.exit(f"summarize.py: {f}: no measurements.structure (fill without measure.structure = true)")
    rows.append((protocol, float(xb), j, m["bulk_packing"]["values"], st))
if not rows:
    sys.exit(f"summarize.py: no */fill.json under {root}")
rows.sort(key=lambda r: (r[0], r[1]))
print("| protocol | X_B | grains | bulk packing | paper | psi_6 local | psi_6 global | crystalline fraction "
      "| Z | Z without rattlers | rattlers | pour + settle (sim s) |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for protocol, xb, j, bp, st in rows:
    fill = j["fill"]
    err = bp.get("packing_fraction_err")
    pack = f"{bp['packing_fraction']:.4f}" + (f" +- {err:.4f}" if err else "")
    print(f"| {protocol} | {xb:g} | {fill['grains_small'] + fill['grains_big']} | {pack} | {PAPER.get(xb, '-')} "
          f"| {st['pile_psi6_local']:.3f} | {st['pile_psi6_global']:.3f} | {st['pile_crystalline_fraction']:.3f} "
          f"| {st['pile_z']:.2f} | {st['pile_z_no_rattlers']:.2f} | {st['pile_rattler_fraction']:.3f} "
          f"| {fill['pour_time_s'] + fill['settle_time_s']:.2f} |")
