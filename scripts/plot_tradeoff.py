#!/usr/bin/python3
"""Plot a `hopper tradeoff` table: cost against flow-rate error, Pareto front marked.

Usage: /usr/bin/python3 scripts/plot_tradeoff.py DIR   (reads DIR/tradeoff.csv, writes DIR/tradeoff.png)
Uses Debian's python3-matplotlib (scripts/setup.sh installs it).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(folder: str) -> None:
    with open(f"{folder}/tradeoff.csv", newline="") as f:
        # Rows of another physics or extra output are in the table, not on the trade plot.
        rows = [r for r in csv.DictReader(f) if r["ok"] == "true" and r.get("informational") != "true"]
    if not rows:
        sys.exit("no successful settings in the table")
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for r in rows:
        cost, dev, err = float(r["wall_per_sim_s"]), abs(float(r["flow_dev"])), float(r["flow_dev_err"])
        pareto = r["pareto"] == "true"
        ax.errorbar(cost, dev, yerr=err, fmt="o" if pareto else "s", color="C3" if pareto else "C0",
                    capsize=3, ms=6)
        ax.annotate(r["setting"], (cost, dev), textcoords="offset points", xytext=(4, 6 + 9 * (len(ax.texts) % 3)),
                    fontsize=7)
    front = sorted((float(r["wall_per_sim_s"]), abs(float(r["flow_dev"]))) for r in rows if r["pareto"] == "true")
    if len(front) > 1:
        ax.plot(*zip(*front), "--", color="C3", lw=1, label="Pareto front")
        ax.legend()
    ax.set_xscale("log")
    ax.set_xlabel("cost: wall seconds per simulated second of discharge")
    ax.set_ylabel("|flow rate - reference| (m_S/s), error bar 1 sigma")
    ax.set_title("speed-for-accuracy trade")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(f"{folder}/tradeoff.png", dpi=120)
    print(f"wrote {folder}/tradeoff.png")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
