"""Several fill folders (`hopper fill --out DIR`, each a fill.json): the piles' structure per
fill protocol (issue 19): the bulk packing fraction, the local psi_6 and the crystalline
fraction against X_B, one line per protocol, the paper's static packings (0.87 monodisperse,
0.83 at X_B 0.5) as stars. Values are the structure observer's and the bulk packing's in
each fill.json (docs/physics.md §6.3, §6.10); a folder without them is refused.

A protocol is the set of the `[fill]` keys that differ among the folders given (the mixture
aside), named by those keys and their values: the figure needs no list of defaults, and two
folders poured alike are one protocol.
"""
from __future__ import annotations

import math

from . import readers, style
from .figures import Skip

PAPER_STATIC = {0.0: 0.87, 0.5: 0.83, 1.0: 0.87}  # the paper's static packing fractions (its Sec. III)
SIZE_IN = (10.5, 3.9)
# How a [fill] key and its value read in a label ("{}" the value).
KEY_NAMES = {"friction": "friction {}", "restitution": "restitution {}", "rain_band_mm": "band {} mm",
             "drop_height_mm": "drop {} mm", "pour_packing_fraction": "pour phi {}", "pour_interval_s": "pour interval {} s"}
# Keys that bound a fill without shaping its pile (a pour that finishes within either limit
# is the same pour): two folders that differ only in these are one protocol.
LIMITS = {"max_time_s"}


def _protocol_keys(rfs) -> list[str]:
    keys = set()
    for rf in rfs:
        keys |= set(rf.scene.get("fill", {}))
    return sorted(k for k in keys - LIMITS if len({repr(rf.scene.get("fill", {}).get(k)) for rf in rfs}) > 1)


# Values that mean "not this protocol" (docs/scene.md [fill]): -1 the scene's material, a
# rain band of 0 the batches; absent in fill.json written before the key existed.
# pour_packing_fraction 0.45: the default batches' (a rain names its own).
OFF = {"friction": -1, "restitution": -1, "rain_band_mm": 0, "drop_height_mm": 0, "pour_packing_fraction": 0.45}


def _label(rf, keys: list[str]) -> str:
    f = rf.scene.get("fill", {})
    parts = []
    for k in keys:
        v = f.get(k)
        if v is None or OFF.get(k) == v:
            continue
        parts.append(KEY_NAMES.get(k, k + " {}").format(f"{v:g}" if isinstance(v, (int, float)) else v))
    return ", ".join(parts) or "default batches"


def prepare_fills_structure(rfs, opt, cache: dict) -> dict:
    keys = _protocol_keys(rfs)
    groups: dict = {}
    for rf in rfs:
        st = ((rf.measurement("structure") or {}).get("values") or {})
        bp = ((rf.measurement("bulk_packing") or {}).get("values") or {})
        if st.get("pile_psi6_local") is None or st.get("pile_crystalline_fraction") is None or \
                bp.get("packing_fraction") is None:
            raise Skip(f"{rf.path}: no pile structure (fill with measure.structure = true) or bulk packing")
        x_b = float(rf.scene.get("grains", {}).get("big_mass_fraction", float("nan")))
        groups.setdefault(_label(rf, keys), []).append(
            (x_b, float(bp["packing_fraction"]), float(bp.get("packing_fraction_err") or float("nan")),
             float(st["pile_psi6_local"]), float(st["pile_crystalline_fraction"])))
    if len({x for g in groups.values() for x, *_ in g}) < 2:
        raise Skip("needs fills of at least two mixtures X_B")
    return {"groups": {k: sorted(v) for k, v in sorted(groups.items())}, "keys": keys, "n": len(rfs)}


def draw_fills_structure(d: dict, opt):
    fig, axes = style.new_figure(1, 3, width_in=SIZE_IN[0], height_in=SIZE_IN[1])
    a_phi, a_psi, a_cry = axes[0]
    for k, (label, pts) in enumerate(d["groups"].items()):
        c = style.PALETTE[k % len(style.PALETTE)]
        xb = [p[0] for p in pts]
        err = [p[2] if math.isfinite(p[2]) else 0.0 for p in pts]
        a_phi.errorbar(xb, [p[1] for p in pts], yerr=err, color=c, marker="o", capsize=3, label=label)
        a_psi.plot(xb, [p[3] for p in pts], color=c, marker="o")
        a_cry.plot(xb, [p[4] for p in pts], color=c, marker="o")
    a_phi.plot(list(PAPER_STATIC), list(PAPER_STATIC.values()), ls="none", marker="*", ms=13, color="black",
               label="paper (static)")
    a_phi.set_ylabel("bulk packing fraction $\\phi$ of the pile")
    a_psi.set_ylabel("local $|\\psi_6|$ of the pile")
    a_cry.set_ylabel("crystalline fraction ($|\\psi_6| \\geq 0.7$)")
    for ax in axes[0]:
        ax.set_xlabel(style.LABELS["XB"])
    a_psi.set_ylim(0, 1)
    a_cry.set_ylim(0, 1)
    # The legend where no line goes: below the crystalline fractions (all >= 0.4 in practice).
    a_cry.legend(*a_phi.get_legend_handles_labels(), loc="lower center", frameon=False, fontsize=style.FONT_SIZE - 3)
    fig.suptitle(f"settled piles by fill protocol ({d['n']} fills, one pile each; packing errors: the observer's, "
                 "not the pile-to-pile scatter)", fontsize=style.FONT_SIZE - 1)
    return fig


FILLS_FIGURES = {"fills_structure": (prepare_fills_structure, draw_fills_structure)}
