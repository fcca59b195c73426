#!/usr/bin/env python3
"""Pile-to-pile scatter of the mean avalanche size <s> (issue 20): do independent piles of one
clogging point agree within the error one pile gives (the standard error over its avalanches)?
Reads the piles' clogging_study.json (seed*/ under the folder given, plus the study's own pile,
box2d_xb0_long, and the DEM pair of trade/cost_D4) and writes a Markdown table with the chi^2
of the piles' means against their own errors.
   /usr/bin/python3 data/clogging/piles/summarize.py data/clogging/piles > data/clogging/piles/piles.md
"""
import glob
import json
import math
import os
import sys

from scipy import stats


def row(path, ratio):
    rows = [r for r in json.load(open(path))["rows"] if abs(r["d_over_dm"] - ratio) < 1e-9]
    if len(rows) != 1:
        sys.exit(f"{path}: expected one row at D/d {ratio}, found {len(rows)}")
    return rows[0]


def piles_table(title, piles):
    """piles: (label, row). Prints one row per pile and the consistency test."""
    print(f"## {title}\n")
    print("| pile | avalanches | <s> (grains) | standard error |")
    print("| --- | --- | --- | --- |")
    for label, r in piles:
        print(f"| {label} | {int(r['avalanches'])} | {r['mean_size']:.1f} | {r['mean_size_stderr']:.1f} |")
    m = [r["mean_size"] for _, r in piles]
    e = [r["mean_size_stderr"] for _, r in piles]
    w = [1 / x**2 for x in e]
    mean = sum(wi * mi for wi, mi in zip(w, m)) / sum(w)
    chi2 = sum(((mi - mean) / ei) ** 2 for mi, ei in zip(m, e))
    n = len(m)
    sd = math.sqrt(sum((mi - sum(m) / n) ** 2 for mi in m) / (n - 1))
    sizes = [s for _, r in piles for s in r["avalanche_sizes"]]
    all_mean = sum(sizes) / len(sizes)
    all_se = math.sqrt(sum((s - all_mean) ** 2 for s in sizes) / (len(sizes) - 1) / len(sizes))
    print(f"\n- weighted mean {mean:.1f} +- {1 / math.sqrt(sum(w)):.1f}; chi^2 of the piles against "
          f"their own errors {chi2:.2f}/{n - 1} (p {stats.chi2.sf(chi2, n - 1):.2f})")
    print(f"- scatter of the piles' <s> (standard deviation) {sd:.1f} against the mean single-pile "
          f"error {sum(e) / n:.1f} (ratio {sd / (sum(e) / n):.2f})")
    print(f"- every avalanche pooled: {all_mean:.1f} +- {all_se:.1f} ({len(sizes)} avalanches)\n")


def main():
    here = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    clog = os.path.dirname(os.path.abspath(here))
    print("# Clogging: pile-to-pile scatter of <s> (issue 20)\n")
    print("Made by `data/clogging/piles/run_piles.sh` (the runs) and `summarize.py` (this table). "
          "Each pile is an independent pour (its own seed); its error is the standard error of "
          "the mean over its avalanches, the error every table of data/clogging/REPORT.md gives.\n")
    box2d = [("seed 1 (the study's, box2d_xb0_long)",
              row(os.path.join(clog, "box2d_xb0_long", "clogging_study.json"), 3.0))]
    for p in sorted(glob.glob(os.path.join(here, "seed*", "clogging_study.json"))):
        box2d.append((os.path.basename(os.path.dirname(p)).replace("seed", "seed "), row(p, 3.0)))
    piles_table("Box2D, monodisperse, D/d 3", box2d)
    dem = [(f"seed {s}", row(os.path.join(clog, "trade", "cost_D4", f"seed{s}", "clogging_study.json"), 4.0))
           for s in (1, 2)]
    piles_table("DEM at E 3e7 Pa (trade/cost_D4), monodisperse, D/d 4", dem)


if __name__ == "__main__":
    main()
