#!/usr/bin/python3
"""Plot a `hopper tradeoff` table: /usr/bin/python3 scripts/plot_tradeoff.py DIR [--dpi N]
(reads DIR/tradeoff.csv, writes DIR/tradeoff.png). The figure is hopperplot.tradeoff_figure's."""
import os
import runpy
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
runpy.run_module("hopperplot.tradeoff_figure", run_name="__main__", alter_sys=True)
