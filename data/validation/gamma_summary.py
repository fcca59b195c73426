"""Issue 20, point 5: the paper's size ratios gamma = 1.2, 1.5 and 2.0 on the reduced scene, as
Markdown beside the paper's Figs. 4 and 6 (no simulation):

    /usr/bin/python3 data/validation/gamma_summary.py > data/validation/gamma.md

Reads gamma_reduced/ (gamma 1.5 and 2, X_B 0.2-1, D 20 and 30 mm, 3 piles per point),
gamma_xb0/ (X_B 0, the small grains alone: the same pile at every gamma, 3 piles per point)
and the campaign's gamma 1.2 runs (table.json here: one pile per point, block errors). Each
point is pooled over its piles by the one rule of physics.md §6.11 (hopperplot.sweep_figures.
pool, the C++ sweep table's): max(between-pile standard error, mean block error / sqrt(N));
one pile keeps its block error. Clogged and unsteady replicas are left out, as in C++.
"""
import json
import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "scripts"))
from hopperplot.sweep_figures import pool  # noqa: E402
from summarize import est  # noqa: E402  (the campaign summary's reader of one estimate)

XBS = (0.0, 0.2, 0.5, 0.8, 1.0)
GAMMAS = (1.2, 1.5, 2.0)
# (table.json, the folder its "results" paths start from): the campaign keeps its runs in runs/
SOURCES = [(HERE / "gamma_reduced",) * 2, (HERE / "gamma_xb0",) * 2, (HERE, HERE / "runs")]


def load():
    """(gamma, X_B, D) -> list of replicas as dicts of (value, error) per quantity, and the
    number of replicas left out for a clog."""
    pts, clogged = {}, {}
    for src, runs in SOURCES:
        table = src / "table.json"
        if not table.is_file():
            continue
        for r in json.loads(table.read_text()):
            if r.get("name", "").startswith("hc_") or r.get("outlet_mm") is None or \
                    round(r["outlet_mm"], 6) not in (20.0, 30.0):
                continue
            xb = round(r["big_mass_fraction"], 6)
            gammas = GAMMAS if xb == 0.0 else (round(r["size_ratio"], 6),)  # X_B 0: no big grain
            if src == HERE and xb == 0.0:
                continue  # the small grains alone come from gamma_xb0's 3 piles
            for g in gammas:
                key = (g, xb, round(r["outlet_mm"], 6))
                if not r.get("ok") or r.get("clogged") or not r.get("steady"):
                    clogged[key] = clogged.get(key, 0) + 1
                    continue
                m = json.loads((runs / r["results"]).read_text())  # est() reads its "measurements"
                pts.setdefault(key, []).append({
                    "q": est(m, "outlet_flow", "flow_rate"),
                    "vn": est(m, "key_area", "normal_velocity"),
                    "phi": est(m, "key_area", "packing_fraction")})
    return pts, clogged


def pooled(reps, q):
    m, e, used = pool([r[q][0] for r in reps], [r[q][1] for r in reps])
    return m, e, used


def cell(reps, q, fmt, n_clog):
    if not reps:
        return "clogged" if n_clog else "-"
    m, e, _ = pooled(reps, q)
    tag = f" ({len(reps)})" if len(reps) != 3 else ""
    tag += f", {n_clog} clogged" if n_clog else ""
    return f"{m:{fmt}} +- {e:{fmt}}{tag}"


def diff(a, b, q):
    """(b - a, its error, sigmas) of two pooled points."""
    ma, ea, _ = pooled(a, q)
    mb, eb, _ = pooled(b, q)
    d, e = mb - ma, math.hypot(ea, eb)
    return d, e, d / e if e > 0 else math.nan


def main():
    pts, clogged = load()
    print("## Q(X_B) at D = 20 and 30 mm (the paper's Fig. 4), outlet flow in m_S/s\n")
    print("Pooled over 3 piles per point (gamma 1.5, 2 and every X_B 0), or one pile with its block error "
          "(gamma 1.2, X_B > 0: the campaign). (n): the replicas pooled where not 3. X_B 0 is the small "
          "grains alone, one set of 3 piles for every gamma. Differences: the two pooled errors in "
          "quadrature; sigma = difference / that error.\n")
    print("| gamma | D (mm) | " + " | ".join(f"X_B {x:g}" for x in XBS) + " | maximum at | X_B 0 -> 0.2 | maximum -> X_B 1 |")
    print("| --- | --- | " + " | ".join("---" for _ in XBS) + " | --- | --- | --- |")
    for g in GAMMAS:
        for d in (20.0, 30.0):
            reps = {x: pts.get((g, x, d), []) for x in XBS}
            cells = [cell(reps[x], "q", ".0f", clogged.get((g, x, d), 0)) for x in XBS]
            have = [x for x in XBS if reps[x]]
            if not have:
                continue
            top = max(have, key=lambda x: pooled(reps[x], "q")[0])
            rise = diff(reps[0.0], reps[0.2], "q") if reps[0.0] and reps[0.2] else None
            fall = diff(reps[top], reps[1.0], "q") if reps[1.0] and top != 1.0 else None
            rs = f"{rise[0]:+.0f} +- {rise[1]:.0f} ({rise[2]:.1f} sigma)" if rise else "-"
            fs = f"{fall[0]:+.0f} +- {fall[1]:.0f} ({fall[2]:.1f} sigma)" if fall else "-"
            print(f"| {g:g} | {d:g} | " + " | ".join(cells) + f" | X_B {top:g} | {rs} | {fs} |")
    print()
    for q, name, fmt in (("vn", "key-area v_n (m/s)", ".4f"), ("phi", "key-area packing fraction", ".4f")):
        print(f"## {name} against X_B at D = 30 mm (the paper's Fig. 6)\n")
        print("| gamma | " + " | ".join(f"X_B {x:g}" for x in XBS) + " | maximum at | X_B 0 -> 0.2 |")
        print("| --- | " + " | ".join("---" for _ in XBS) + " | --- | --- |")
        for g in GAMMAS:
            reps = {x: pts.get((g, x, 30.0), []) for x in XBS}
            have = [x for x in XBS if reps[x]]
            if not have:
                continue
            top = max(have, key=lambda x: pooled(reps[x], q)[0])
            rise = diff(reps[0.0], reps[0.2], q) if reps[0.0] and reps[0.2] else None
            rs = f"{rise[0]:+{fmt}} +- {rise[1]:{fmt}} ({rise[2]:.1f} sigma)" if rise else "-"
            print(f"| {g:g} | " + " | ".join(cell(reps[x], q, fmt, clogged.get((g, x, 30.0), 0)) for x in XBS)
                  + f" | X_B {top:g} | {rs} |")
        print()


if __name__ == "__main__":
    main()
