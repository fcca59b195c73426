"""Ours vs LAMMPS for one crosscheck case (scripts/crosscheck_lammps.sh): the outlet flow
rate and the other shared scalars, with ratio +- error and z = difference / combined error.

    python3 scripts/crosscheck_table.py data/crosscheck/lammps/CASE    (reads ours/lammps.results.json)
"""
import json
import math
import sys


def est(r, meas, key):
    e = r["measurements"].get(meas, {}).get("estimates", {}).get(key)
    return (e["mean"], e["stderr"], e.get("steady")) if e else (math.nan, math.nan, None)


def main(d):
    ours = json.load(open(f"{d}/ours.results.json"))
    lmp = json.load(open(f"{d}/lammps.results.json"))
    print(f"# {d}\n")
    print(f"ours: {ours['engine']} {ours['version']} ({ours['git']}); other: {lmp['version']}; "
          f"{ours['grains']} grains; measured {ours['timing']['measured_sim_s']:.3g} s (ours), "
          f"{lmp['timing']['measured_sim_s']:.3g} s (LAMMPS)\n")
    print("| quantity | ours | LAMMPS | LAMMPS / ours | z |")
    print("| --- | --- | --- | --- | --- |")
    (qa, ea, sa), (qb, eb, sb) = est(ours, "outlet_flow", "flow_rate"), est(lmp, "outlet_flow", "flow_rate")
    ratio = qb / qa
    rerr = abs(ratio) * math.hypot(ea / qa, eb / qb)
    z = (qb - qa) / math.hypot(ea, eb)
    print(f"| outlet flow rate (m_S/s) | {qa:.1f} +- {ea:.1f}{'' if sa else ' (NOT steady)'} | "
          f"{qb:.1f} +- {eb:.1f}{'' if sb else ' (NOT steady)'} | {ratio:.4f} +- {rerr:.4f} | {z:+.2f} |")
    pa = ours["measurements"].get("bulk_packing", {}).get("values", {}).get("packing_fraction", math.nan)
    pb = lmp["measurements"].get("bulk_packing", {}).get("values", {}).get("packing_fraction", math.nan)
    print(f"| bulk packing of the pile at the opening | {pa:.4f} | {pb:.4f} | {pb / pa:.5f} | (same pile) |")
    ka = ours["measurements"]["kinetic_energy"]["series"]["kinetic_energy"]["values"]
    kb = lmp["measurements"]["kinetic_energy"]["series"]["kinetic_energy"]["values"]
    ma, mb = sum(ka) / len(ka), sum(kb) / len(kb)
    print(f"| mean kinetic energy, measured window (J) | {ma:.4g} | {mb:.4g} | {mb / ma:.4f} | |")
    n = min(len(ka), len(kb), 5)
    diffs = ", ".join(f"{(kb[i] - ka[i]) / ka[i]:+.1e}" for i in range(n))
    print(f"| kinetic energy, first {n} samples: (LAMMPS - ours) / ours | {diffs} | | | |")
    ta, tb = ours["timing"], lmp["timing"]
    print(f"| recycled grains | {ta['recycled']} | {tb['recycled']} | | |")
    print(f"| particle-steps/s (1 core, shared machine) | {ta['particle_steps_per_s']:.3g} | "
          f"{tb['particle_steps_per_s']:.3g} | {tb['particle_steps_per_s'] / ta['particle_steps_per_s']:.3f} | |")
    print()
    print(f"SUMMARY {d.rstrip('/').split('/')[-1]} Q_ours {qa:.2f} {ea:.2f} Q_lammps {qb:.2f} {eb:.2f} "
          f"ratio {ratio:.4f} {rerr:.4f} z {z:+.2f}")


if __name__ == "__main__":
    main(sys.argv[1])
