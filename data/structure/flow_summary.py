"""Issue 19, point 4: the flow of the frictionless-fill piles (the protocol closest to the
paper's packings) beside the default batches, as Markdown:

    /usr/bin/python3 data/structure/flow_summary.py > data/structure/flow.md

No simulation. Reads
- full fill, D = 30 mm, one pile per protocol and mixture: data/structure/flow_frictionless_D30
  (frictionless), data/structure/flow_rain_D30 (the rain piles, flow_rain_D30.sh) and
  data/validation/fig5_full_D30 (batches), all with measure.structure;
- reduced scene, 5 outlets, X_B 0 / 0.5 / 1: data/structure/flow_frictionless_reduced (3 piles
  per point; its table.json has the pooled errors, its beverloo.json the fits) and the
  validation campaign (data/validation/table.json, beverloo.json: batches, one pile per point).

The angular profile's shape (the paper's Fig. 7: monodisperse "fluctuating", bidisperse
"parabolic"): a parabola in theta fitted to the key area's v_n(theta) over its 18 sectors,
weighted by the sectors' block errors; chi^2/ndf of that fit measures how far the profile
departs from a parabola beyond its noise (about 1 for a parabola; a fluctuating profile, larger).
"""
import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
VAL = HERE.parent / "validation"
sys.path.insert(0, str(VAL))
import hc_thresholds  # noqa: E402  (the funnel-depth rule for runs older than the observer's)
sys.path.insert(0, str(HERE.parents[1] / "scripts"))
from hopperplot.sweep_figures import pool  # noqa: E402  (the pooling rule of physics.md §6.11)
FULL = [("frictionless", HERE / "flow_frictionless_D30"), ("rain", HERE / "flow_rain_D30"),
        ("batches", VAL / "fig5_full_D30")]
XBS = (0.0, 0.5, 1.0)
PAPER_K = {0.0: 1.43, 0.5: 1.90, 1.0: 1.95}
PAPER_PILE = {0.0: 0.87, 0.5: 0.83, 1.0: 0.87}


def run_dir(base: Path, xb: float) -> Path:
    return base / f"big_mass_fraction-{xb:g}"


def est(m, name, key):
    e = m[name]["estimates"][key]
    return e["mean"], e["stderr"]


def parabola_chi2(profile):
    th = np.radians(np.asarray(profile["x"], float))
    y, e = np.asarray(profile["mean"], float), np.asarray(profile["stderr"], float)
    ok = np.isfinite(y) & np.isfinite(e) & (e > 0)
    a = np.vstack([np.ones(ok.sum()), th[ok], th[ok] ** 2]).T / e[ok, None]
    coef, *_ = np.linalg.lstsq(a, y[ok] / e[ok], rcond=None)
    r = y[ok] / e[ok] - a @ coef
    ndf = int(ok.sum()) - 3
    return float(r @ r), ndf


def funnel_depth(c) -> str:
    """The run's columns.funnel_depth_mm with its block error, or hc_thresholds.py's rule on its
    profiles (runs older than the observer's H_f: no error)."""
    v, e = c["values"].get("funnel_depth_mm"), c["values"].get("funnel_depth_err_mm")
    if v is not None:
        return f"{v:.1f} +- {e:.1f}" if e is not None and math.isfinite(e) else f"{v:.1f}"
    pe, pb = c["profiles"]["vy_E"], c["profiles"]["vy_B"]
    return f"{hc_thresholds.funnel_depth(pe['x'], pe['mean'], pb['mean']):.1f}"


def full_fill_table():
    print("### Full fill (the paper's pile), D = 30 mm, one pile each\n")
    print("| protocol | X_B | pile packing | paper | pile psi_6 local | crystalline | psi_6 local in flow: bulk / key area "
          "| crystalline in flow: bulk / key area | Q (m_S/s) | key-area v_n (m/s) | key-area phi | H_c (mm, t 0.1) "
          "| H_f (mm) | v_n(theta) vs a parabola: chi2/ndf |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for proto, base in FULL:
        for xb in XBS:
            d = run_dir(base, xb)
            if not (d / "results.json").is_file():
                print(f"| {proto} | {xb:g} | (not run) | | | | | | | | | | | |")
                continue
            m = json.loads((d / "results.json").read_text())["measurements"]
            st = m["structure"]
            pv, pe = st["values"], st["estimates"]
            q = est(m, "outlet_flow", "flow_rate")
            vn = est(m, "key_area", "normal_velocity")
            phi = est(m, "key_area", "packing_fraction")
            c = m["columns"]
            hc, hce = c["values"]["critical_height_mm"], c["values"]["critical_height_err_mm"]
            chi2, ndf = parabola_chi2(m["key_area"]["profiles"]["normal_velocity"])
            hc_s = f"{hc:.0f} +- {hce:.0f}" if hce is not None and math.isfinite(hce) else f"{hc:.0f}"
            print(f"| {proto} | {xb:g} | {m['bulk_packing']['values']['packing_fraction']:.3f} | {PAPER_PILE[xb]:g} "
                  f"| {pv['pile_psi6_local']:.3f} | {pv['pile_crystalline_fraction']:.3f} "
                  f"| {pe['bulk_psi6_local']['mean']:.3f} / {pe['key_area_psi6_local']['mean']:.3f} "
                  f"| {pe['bulk_crystalline_fraction']['mean']:.3f} / {pe['key_area_crystalline_fraction']['mean']:.3f} "
                  f"| {q[0]:.0f} +- {q[1]:.0f} | {vn[0]:.3f} +- {vn[1]:.3f} | {phi[0]:.3f} +- {phi[1]:.3f} | {hc_s} "
                  f"| {funnel_depth(c)} | {chi2:.1f}/{ndf} |")
    print()


def fits(path: Path):
    if not path.is_file():
        return {}
    return {round(f["x_b"], 6): f for f in json.loads(path.read_text())["fits"] if f.get("size_ratio", 1.2) == 1.2}


def k_text(f):
    if f is None:
        return "-"
    band = f" [{f['k_lo']:.2f}, {f['k_hi']:.2f}]" if "k_lo" in f else ""  # older fits carry no profile interval
    return f"{f['k']:.2f} +- {f['k_err']:.2f}{band}, chi2/ndf {f['chi2']:.1f}/{f['ndf']}"


def reduced_tables():
    fr = fits(HERE / "flow_frictionless_reduced/beverloo.json")
    ba = fits(VAL / "beverloo.json")
    print("### Beverloo k, reduced scene, D = 13-30 mm\n")
    print("| X_B | k frictionless fill (3 piles, pooled errors; 95 % profile) | errors | k batches (campaign, one pile) | errors | paper |")
    print("| --- | --- | --- | --- | --- | --- |")
    for xb in XBS:
        f, b = fr.get(xb), ba.get(xb)
        print(f"| {xb:g} | {k_text(f)} | {f.get('error_used', '-') if f else '-'} | {k_text(b)} "
              f"| {b.get('error_used', 'block') if b else '-'} | {PAPER_K[xb]:g} |")
    print()
    tf = HERE / "flow_frictionless_reduced/table.json"
    tb = VAL / "table.json"
    if not tf.is_file():
        return
    rows_f = json.loads(tf.read_text())
    rows_b = json.loads(tb.read_text())
    pts = {}
    for r in rows_f:
        p = r.get("point_flow") or {}
        if r.get("replica") != 0 or not p:
            continue
        pts[(round(r["big_mass_fraction"], 6), r["outlet_mm"])] = (p.get("mean"), p.get("err"), p.get("replicas"))
    base = {(round(r["big_mass_fraction"], 6), r["outlet_mm"]): (r["flow_mS_per_s"], r["flow_err"]) for r in rows_b
            if r.get("ok") and r.get("big_mass_fraction") is not None and r.get("outlet_mm") is not None}
    print("### Q(X_B) on the reduced scene (m_S/s): frictionless fill (pooled over 3 piles) / batches (one pile, block error)\n")
    outlets = sorted({k[1] for k in pts})
    print("| D (mm) | " + " | ".join(f"X_B {xb:g}" for xb in XBS) + " |")
    print("| --- | " + " | ".join("---" for _ in XBS) + " |")
    for d in outlets:
        cells = []
        for xb in XBS:
            f = pts.get((xb, d))
            b = base.get((xb, d))
            fs = f"{f[0]:.0f} +- {f[1]:.0f}" if f and f[0] is not None else "-"
            bs = f"{b[0]:.0f} +- {b[1]:.0f}" if b else "-"
            cells.append(f"{fs} / {bs}")
        print(f"| {d:g} | " + " | ".join(cells) + " |")
    print()


def replicas_table():
    """Full fill, D = 30 mm, the frictionless fill with 3 piles per mixture
    (flow_frictionless_D30_replicas/, replica 0 the one-pile study's run): Q from the sweep's
    pooled table, H_f pooled here by the same rule (hopperplot.sweep_figures.pool)."""
    base = HERE / "flow_frictionless_D30_replicas"
    if not (base / "table.json").is_file():
        return
    rows = json.loads((base / "table.json").read_text())
    print("### Full fill, D = 30 mm, frictionless fill, 3 piles per mixture (pooled errors)\n")
    print("| X_B | H_f per pile (mm) | H_f pooled (mm) | Q per pile (m_S/s) | Q pooled (m_S/s) | Q: chi2/ndf of the piles |")
    print("| --- | --- | --- | --- | --- | --- |")
    for xb in XBS:
        mine = sorted((r for r in rows if round(r["big_mass_fraction"], 6) == xb and r.get("ok")),
                      key=lambda r: r["replica"])
        if not mine:
            continue
        hf, hfe, qs = [], [], []
        for r in mine:
            c = json.loads((base / r["results"]).read_text())["measurements"]["columns"]
            v, e = c["values"].get("funnel_depth_mm"), c["values"].get("funnel_depth_err_mm")
            if v is None:  # a run older than the observer's H_f
                pe, pb = c["profiles"]["vy_E"], c["profiles"]["vy_B"]
                v, e = hc_thresholds.funnel_depth(pe["x"], pe["mean"], pb["mean"]), math.nan
            hf.append(v), hfe.append(e if e is not None else math.nan), qs.append(r["flow_mS_per_s"])
        m, err, used = pool(hf, hfe)
        pf = mine[0]["point_flow"]
        print(f"| {xb:g} | {', '.join(f'{v:.1f}' for v in hf)} | {m:.1f} +- {err:.1f} ({used}) "
              f"| {', '.join(f'{q:.0f}' for q in qs)} | {pf['mean']:.0f} +- {pf['err']:.0f} ({pf['error_used']}) "
              f"| {pf['chi2']:.1f}/{pf['ndf']} (p {pf['p_value']:.2g}) |")
    print()


def main():
    full_fill_table()
    replicas_table()
    reduced_tables()


if __name__ == "__main__":
    main()
