"""The speed-for-accuracy plot of `hopper tradeoff`: cost against flow-rate error, the
Pareto front marked, in the project's style.

Usage: PYTHONPATH=scripts python3 -m hopperplot.tradeoff_figure DIR [--dpi N]
(also /usr/bin/python3 scripts/plot_tradeoff.py DIR): reads DIR/tradeoff.csv
(readers.read_tradeoff), writes DIR/tradeoff.png atomically. Rows that failed, and
informational rows (another physics or extra output), are in the table, not on the plot.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import missing_dependency

if __name__ == "__main__" and (why := missing_dependency()):  # exit 2 with the fix, not a traceback
    print(why, file=sys.stderr)
    sys.exit(2)

from . import readers, style  # noqa: E402
from .readers import PlotInputError  # noqa: E402

SIZE_IN = (7.5, 5.0)


def prepare(folder: str) -> list[dict]:
    rows = [r for r in readers.read_tradeoff(folder) if r["ok"] and not r["informational"]]
    if not rows:
        raise PlotInputError(f"{Path(folder) / 'tradeoff.csv'}: no successful settings to plot")
    return rows


def draw(rows: list[dict]):
    fig, axes = style.new_figure(width_in=SIZE_IN[0], height_in=SIZE_IN[1])
    ax = axes[0, 0]
    for k, r in enumerate(rows):
        c = style.HIGHLIGHT_COLOR if r["pareto"] else style.PALETTE[0]
        ax.errorbar(r["wall_per_sim_s"], abs(r["flow_dev"]), yerr=r["flow_dev_err"], fmt="o" if r["pareto"] else "s",
                    color=c, capsize=3, ms=6)
        ax.annotate(r["setting"], (r["wall_per_sim_s"], abs(r["flow_dev"])), textcoords="offset points",
                    xytext=(4, 6 + 9 * (k % 3)), fontsize=style.FONT_SIZE - 4)
    front = sorted((r["wall_per_sim_s"], abs(r["flow_dev"])) for r in rows if r["pareto"])
    if len(front) > 1:
        ax.plot(*zip(*front), "--", color=style.HIGHLIGHT_COLOR, lw=1, label="Pareto front")
        ax.legend(frameon=False)
    ax.set_xscale("log")
    ax.set_xlabel("cost: wall seconds per simulated second of discharge")
    ax.set_ylabel("|Q - reference| ($m_S$/s), error bar 1$\\sigma$")
    ax.set_title("speed-for-accuracy trade")
    ax.grid(True, which="both", alpha=0.3)
    return fig


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="plot_tradeoff", description=__doc__.split("\n")[0])
    p.add_argument("dir", help="the folder of `hopper tradeoff` (tradeoff.csv)")
    p.add_argument("--dpi", type=int, default=120)
    a = p.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        rows = prepare(a.dir)
    except PlotInputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    import matplotlib

    matplotlib.use("Agg")
    out = Path(a.dir) / "tradeoff.png"
    w, h = style.save_figure(draw(rows), out, a.dpi)
    print(f"wrote {out} ({w} x {h} px)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
