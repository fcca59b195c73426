"""Issue 18: every measured candidate cause of the factor 3 between our velocities and the
paper's labels, in one table (far-field v, key-area v_n, Q, the static packing, k where
measured), beside the paper's labels (X_B 0.5, D = 30 mm: far field 0.045 m/s, key area
0.06 m/s), as Markdown:

    /usr/bin/python3 data/validation/hypotheses.py > data/validation/hypotheses.md

No simulation; each row names the committed run and the sweep file that made it. Far-field
speed: |v_y| of the columns A..E (0 to 40 mm from the axis, results.json's column profiles)
averaged over heights 100-150 mm above the baffles at the full fill (425 mm, the paper's pile),
50-100 mm on the reduced scene (fill 175 mm: its top 50 mm are the crater where recycled
grains land); its error is the mean of the cells' block errors (the cells of one run are
correlated: not divided by sqrt(n), and not the error of their average). Errors are one run's blocks (the pile-to-pile or trajectory scatter, 2-3 % of
Q, comes on top: hc_thresholds.md, REPORT.md). k: the Beverloo fit of the sweep's beverloo.json
over D = 16, 20, 25, 30 mm (block errors), beside the campaign's fit over the same four.
"""
import json
from pathlib import Path

from paper_velocities import far_field  # the columns' far-field speed, one rule

HERE = Path(__file__).resolve().parent
PAPER_FAR, PAPER_KEY = 0.045, 0.06
K_CAMPAIGN_4 = "2.25 +- 0.11"  # the campaign's X_B 0.5 runs at D 16-30 mm (REPORT.md, plate friction)


def beverloo_k(path: Path) -> str:
    f = json.loads(path.read_text())["fits"][0]
    return f"{f['k']:.2f} +- {f['k_err']:.2f}"


ROWS = [  # (setting, scene, run, sweep file, k)
    ("defaults (g 9.81, mu_p 0, e 0.5, S_t 8 G*)", "full", HERE / "fig5_full_D30/big_mass_fraction-0.5",
     "fig5_full_D30.toml", None),
    ("defaults, the earlier trajectory of the same pile", "full", HERE.parent / "runs/paper_D30",
     "data/runs/README.md", None),
    ("g / 10 (every time x sqrt(10))", "full", HERE / "gravity_tenth_D30/outlet_mm-30", "gravity_tenth_D30.toml", None),
    ("defaults", "reduced", HERE / "plate_friction_D30/friction-0", "plate_friction_D30.toml", K_CAMPAIGN_4),
    ("plate friction mu_p 0.1", "reduced", HERE / "plate_friction_D30/friction-0.1", "plate_friction_D30.toml",
     "k_plate"),
    ("plate friction mu_p 0.2", "reduced", HERE / "plate_friction_D30/friction-0.2", "plate_friction_D30.toml", None),
    ("restitution e 0.1", "reduced", HERE / "contact_hypotheses_D30/e0.1", "contact_hypotheses_D30.toml", None),
    ("restitution e 0.3", "reduced", HERE / "contact_hypotheses_D30/e0.3", "contact_hypotheses_D30.toml", None),
    ("restitution e 0.7", "reduced", HERE / "contact_hypotheses_D30/e0.7", "contact_hypotheses_D30.toml", None),
    ("restitution e 0.9", "reduced", HERE / "contact_hypotheses_D30/e0.9", "contact_hypotheses_D30.toml", None),
    ("S_t = 8 E* (the paper's printed law)", "reduced", HERE / "contact_hypotheses_D30/st_paper",
     "contact_hypotheses_D30.toml", None),
    ("g / 10 (every time x sqrt(10))", "reduced", HERE / "gravity_tenth_k/outlet_mm-30", "gravity_tenth_k.toml", "k_g10"),
]
K_FILES = {"k_plate": HERE / "plate_friction_k/beverloo.json", "k_g10": HERE / "gravity_tenth_k/beverloo.json"}


def main():
    print("| setting | scene | far-field v (m/s) | / paper 0.045 | key-area v_n (m/s) | / paper 0.06 | Q (m_S/s) "
          "| Q / the scene's defaults | static packing | k (D 16-30 mm) | run (sweep file) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    base = {}
    for setting, scene, run, sweep, k in ROWS:
        m = json.loads((run / "results.json").read_text())["measurements"]
        lo, hi = (100.0, 150.0) if scene == "full" else (50.0, 100.0)
        v, ve = far_field(m["columns"], lo, hi)
        vn = m["key_area"]["estimates"]["normal_velocity"]
        q = m["outlet_flow"]["estimates"]["flow_rate"]
        base.setdefault(scene, q["mean"])
        pile = m["bulk_packing"]["values"]["packing_fraction"]
        k_text = beverloo_k(K_FILES[k]) if k in K_FILES else (k or "-")
        rel = run.relative_to(HERE.parent.parent)
        print(f"| {setting} | {scene} | {v:.3f} +- {ve:.3f} | {v / PAPER_FAR:.2f} | {vn['mean']:.3f} +- {vn['stderr']:.3f} "
              f"| {vn['mean'] / PAPER_KEY:.2f} | {q['mean']:.0f} +- {q['stderr']:.0f} | {q['mean'] / base[scene]:.3f} "
              f"| {pile:.3f} | {k_text} | {rel} ({sweep}) |")


if __name__ == "__main__":
    main()
