#!/usr/bin/env bash
# `hopper plot` as a user meets it: hand-made schema-2 results (make_fake_results.py:
# key_area, fields, columns of known shapes, a fields.bin), one real tiny run, a schema-1
# results file, a sweep of fakes; which PNGs appear at which pixel sizes, the skipped
# figures reported, the Beverloo curves taken from beverloo.json (no refit), and
# exit code 2 with nothing written for every bad input.
set -u
hopper=$(realpath "$1")  # absolute: one check runs in another directory
cd "$(dirname "$0")/../.."
py=/usr/bin/python3
if ! $py -c "import matplotlib, numpy, PIL" 2>/dev/null; then
  echo "SKIP: $py lacks matplotlib/numpy/PIL (bash scripts/setup.sh)"
  exit 0
fi
EXPECT_REGEX=1
source tests/harness.sh
size() { $py -c "from PIL import Image; print(*Image.open('$1').size)"; }
has_size() {  # has_size FILE "W H"
  [ -f "$1" ] || { bad "$1 was not written"; return; }
  local s
  s=$(size "$1")
  [ "$s" = "$2" ] && ok || bad "$1 is $s px (wanted $2)"
}
fake() { $py tests/plot/make_fake_results.py "$@"; }
single=(fig2_force_map snapshot_species fig5_packing_map fig5_velocity_map fig7_key_area_profiles fig8_columns flow_series
        avalanche_sizes avalanche_survival pile_psi6 fig_psi6_map)

# --- one hand-made run: every figure but the snapshot (it has none), at fixed sizes ------
fake "$tmp/fake"
expect 0 "skipped snapshot_species.png: .* has no snapshots" -- "$hopper" plot "$tmp/fake"
# No pile.bin and no psi6_local array (measure.structure off): both psi_6 figures skipped, saying why.
echo "$out" | grep -q "^skipped pile_psi6.png: .*fake: no pile.bin" && ok || bad "pile_psi6 without a pile: $out"
echo "$out" | grep -q "^skipped fig_psi6_map.png: .*no \"psi6_local\" array .*measure.structure = true" && ok ||
  bad "fig_psi6_map without the field: $out"
f="$tmp/fake"
has_size "$f/fig2_force_map.png" "810 840"      # 5.4 x 5.6 in at 150 dpi
has_size "$f/fig5_packing_map.png" "810 840"
has_size "$f/fig5_velocity_map.png" "810 840"
has_size "$f/fig7_key_area_profiles.png" "1050 435"  # 7.0 x 2.9 in
has_size "$f/fig8_columns.png" "810 720"        # 5.4 x 4.8 in
has_size "$f/flow_series.png" "1050 480"        # 7.0 x 3.2 in
[ ! -e "$f/snapshot_species.png" ] && ok || bad "snapshot_species.png drawn for a run without snapshots"
ls -a "$f" | grep -q '\.tmp' && bad "a temporary PNG was left behind" || ok
# A results.json path, --out, --dpi (sizes scale with it), --only repeated and comma-separated.
expect 0 "wrote .*flow_series.png (700 x 320 px)" -- "$hopper" plot "$f/results.json" --out "$tmp/only" --dpi 100 \
  --only fig2_force_map --only fig8_columns,flow_series.png
[ "$(ls "$tmp/only" | tr '\n' ' ')" = "fig2_force_map.png fig8_columns.png flow_series.png " ] && ok ||
  bad "--only wrote: $(ls "$tmp/only")"
has_size "$tmp/only/fig2_force_map.png" "540 560"
# The force map is drawn from the grid: the contour colour of the top level (50) appears,
# and moving the levels above the data (--force-levels 500) removes it.
expect 0 "wrote" -- "$hopper" plot "$f" --out "$tmp/lv" --only fig2_force_map --force-levels 500
n_level() { $py -c "
from PIL import Image; import numpy as np
a = np.asarray(Image.open('$1').convert('RGB')).astype(int)
print(int(((abs(a[..., 0] - 0x00) < 20) & (abs(a[..., 1] - 0x72) < 20) & (abs(a[..., 2] - 0xB2) < 20)).sum()))"; }
[ "$(n_level "$f/fig2_force_map.png")" -gt 300 ] && [ "$(n_level "$tmp/lv/fig2_force_map.png")" -lt 50 ] && ok ||
  bad "contour of level 50: $(n_level "$f/fig2_force_map.png") px drawn, $(n_level "$tmp/lv/fig2_force_map.png") px with levels above the data"

# H_c at the column top is a lower bound (issue 23): "H_c >= 148 mm", never "+- 0", also for
# results written before critical_height_kind (at_top with an error of 0).
out=$($py - "$tmp/fake" <<'PY'
import json, sys
from pathlib import Path
sys.path.insert(0, "scripts")
from hopperplot import figures, readers
r = json.loads((Path(sys.argv[1]) / "results.json").read_text())
c = r["measurements"]["columns"]
c["values"] = {"critical_height_mm": 147.5, "critical_height_err_mm": 0.0}
c["extra"]["critical_height_at_top"] = True
top = Path(sys.argv[1] + "_top"); top.mkdir(exist_ok=True)
(top / "results.json").write_text(json.dumps(r))
hc = figures.prepare_columns(readers.read_results(top), None, {})["hc"]
new = readers.critical_height(readers.read_results(sys.argv[1]))
print(hc.lower_bound, hc.err_mm, hc.label(), "|", new.lower_bound, new.label())
PY
)
echo "$out" | grep -qF 'True None $H_c \geq$ 148 mm (lower bound' && echo "$out" | grep -qF '| False $H_c$ = 60 $\pm$ 5 mm' &&
  ok || bad "H_c lower bound label: $out"
expect 0 "wrote .*fig8_columns.png" -- "$hopper" plot "$tmp/fake_top" --only fig8_columns

# --- a real tiny run (as tests/plot/test_movie.sh makes it): its snapshot and flow series --
tiny=(--set fill.grain_count=150 --set hopper.height_mm=60 --set fill.fill_height_mm=40
      --set run.transient_s=0.02 --set run.duration_s=0.1 --set output.snapshot_interval_s=0.05
      --set output.vtp=false --quiet)
expect 0 "150 grains" -- "$hopper" run data/scenes/default.toml --out "$tmp/real" "${tiny[@]}"
expect 0 "wrote" -- "$hopper" plot "$tmp/real"
has_size "$tmp/real/snapshot_species.png" "1050 900"  # 7.0 x 6.0 in
has_size "$tmp/real/flow_series.png" "1050 480"
for n in "${single[@]}"; do  # every figure is either drawn or skipped with its reason
  [ -f "$tmp/real/$n.png" ] || echo "$out" | grep -q "^skipped $n.png: " && ok || bad "$n neither drawn nor reported"
done

# A flow run (no unclogging): no avalanche figures, each skipped saying why; --only refuses them.
for n in avalanche_sizes avalanche_survival; do
  [ ! -e "$tmp/real/$n.png" ] && echo "$out" | grep -q "^skipped $n.png: .*no avalanche statistics: not a clog run" && ok ||
    bad "$n for a flow run: drawn or not reported"
done
expect 2 "only avalanche_sizes: cannot draw it: .*not a clog run" -- "$hopper" plot "$tmp/real" --only avalanche_sizes \
  --out "$tmp/real_av"
[ ! -e "$tmp/real_av" ] && ok || bad "a refused --only avalanche_sizes wrote $tmp/real_av"

# --- psi_6 (physics.md §6.10): the small hopper with measure.structure, a fill folder ------
# The run draws its pile by |psi_6| (from pile.bin, through `hopper export structure`) and the
# psi6_local map; the numbers drawn are the results' (the observer's pile and bulk values).
expect 0 "" -- "$hopper" run tests/scenes/small_hopper.toml --set measure.structure=true --set run.duration_s=0.1 \
  --out "$tmp/psi" --quiet
expect 0 "wrote $tmp/psi/fig_psi6_map.png (810 x 840 px)" -- "$hopper" plot "$tmp/psi"
[ -f "$tmp/psi/pile_psi6.png" ] && ok || bad "pile_psi6.png not drawn for a run with its pile.bin"
psi_check() {  # psi_check DIR: prints the fill protocol drawn, then "ok" or what differs
  HOPPER_EXE="$hopper" PYTHONPATH=scripts $py - "$1" <<'PY'
import json, sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
from hopperplot import figures, readers
rf = readers.read_results(sys.argv[1])
r = json.load(open(rf.path))
bad = []
d = figures.prepare_pile_psi6(rf, figures.Options(), {})
ax = figures.draw_pile_psi6(d, figures.Options()).axes[0]
title = ax.get_title().replace("\n", " ")
s = r["measurements"].get("structure")
# The drawn pile values are the observer's (results) when it ran, else the export's header.
want = s["values"]["pile_psi6_local"] if s else d["ps"].number("pile_psi6_local")
if f"local {want:.3f}" not in title:
    bad.append(f"pile_psi6: local {want:.3f} not in the title: {title}")
pk = r["measurements"]["bulk_packing"]["values"]["packing_fraction"]
if f"packing {pk:.3f}" not in title:
    bad.append(f"pile_psi6: packing {pk:.3f} not in the title")
grains = [c for c in ax.collections if c.get_gid() == "grains"][0]
if len(grains.get_array()) != r["grains"] or not np.array_equal(np.asarray(grains.get_array()), d["ps"].psi6_abs):
    bad.append(f"pile_psi6: {len(grains.get_array())} disks coloured, {r['grains']} grains")
print("fill:" + (d["fill"] or "-"))
if s:
    e = s["estimates"]["bulk_psi6_local"]
    d2 = figures.prepare_psi6_map(rf, figures.Options(), {})
    t2 = figures.draw_psi6_map(d2, figures.Options()).axes[0].get_title()
    if f"bulk_psi6_local = {e['mean']:.3f}" not in t2:
        bad.append(f"fig_psi6_map: {e['mean']:.3f} not in the title: {t2}")
    psi = d2["f"].arrays["psi6_local"]
    if np.nanmin(psi) < 0 or np.nanmax(psi) > 1 + 1e-12:
        bad.append("fig_psi6_map: values outside [0, 1]")
print("ok" if not bad else "; ".join(bad))
PY
}
got=$(psi_check "$tmp/psi")
[ "$(echo "$got" | tail -1)" = ok ] && ok || bad "psi_6 figures of a run: $got"
# Without HOPPER_EXE (python -m directly): the pile figure is skipped saying how to get it.
expect 0 "skipped pile_psi6.png: psi_6 is measured by the hopper executable" -- \
  env -u HOPPER_EXE PYTHONPATH=scripts $py -m hopperplot.plot "$tmp/psi" --out "$tmp/psi_noexe"
# A fields.bin written before the psi6 array (six arrays) still reads: the maps drawn, the
# psi_6 map skipped saying why.
mkdir -p "$tmp/psi_old" && $py - "$tmp/psi" "$tmp/psi_old" <<'PY'
import json, sys
from pathlib import Path
a, b = Path(sys.argv[1]), Path(sys.argv[2])
r = json.loads((a / "results.json").read_text())
ex = r["measurements"]["fields"]["extra"]
n = ex["nx"] * ex["ny"] * 8
assert ex["arrays"][-1] == "psi6_local", ex["arrays"]
ex["arrays"] = ex["arrays"][:-1]
ex.pop("psi6_definition")
(b / "results.json").write_text(json.dumps(r))
(b / "fields.bin").write_bytes((a / "fields.bin").read_bytes()[:-n])
PY
expect 0 "skipped fig_psi6_map.png: .*no \"psi6_local\" array" -- "$hopper" plot "$tmp/psi_old"
[ -f "$tmp/psi_old/fig5_packing_map.png" ] && [ ! -e "$tmp/psi_old/fig_psi6_map.png" ] && ok ||
  bad "fields.bin without psi6_local: $(ls "$tmp/psi_old")"
# A fill folder (fill.json + pile.bin), frictionless monodisperse: the pile figure only, its
# fill protocol named; figures of a flow refused.
expect 0 "" -- "$hopper" fill tests/scenes/small_hopper.toml --set fill.friction=0 --set grains.big_mass_fraction=0 \
  --out "$tmp/fill0" --quiet
expect 0 "wrote $tmp/fill0/pile_psi6.png" -- "$hopper" plot "$tmp/fill0"
[ "$(ls "$tmp/fill0" | grep png)" = "pile_psi6.png" ] && ok || bad "a fill folder drew: $(ls "$tmp/fill0")"
got=$(psi_check "$tmp/fill0")
[ "$(echo "$got" | tail -1)" = ok ] && echo "$got" | grep -q "^fill:.*fill.friction=0" && ok || bad "fill folder psi_6: $got"
expect 2 "--only fig2_force_map: a fill folder has a pile only" -- "$hopper" plot "$tmp/fill0" --only fig2_force_map \
  --out "$tmp/err/fill"
# Several fill folders (issue 19): packing, psi_6 and crystalline fraction per protocol, the
# protocol named by the [fill] keys that differ; a fill folder beside a run is refused.
expect 0 "wrote $tmp/fills/fills_structure.png" -- "$hopper" plot data/structure/batches_xb0 data/structure/batches_xb1 \
  data/structure/frictionless_xb0 data/structure/frictionless_xb1 --out "$tmp/fills"
has_size "$tmp/fills/fills_structure.png" "1575 585"  # 10.5 x 3.9 in
got=$(PYTHONPATH=scripts $py -c "
import sys
from hopperplot import readers, fill_figures as ff
rfs = [readers.read_results(p) for p in sys.argv[1:]]
d = ff.prepare_fills_structure(rfs, None, {})
print({k: [round(p[1], 3) for p in v] for k, v in d['groups'].items()})" data/structure/batches_xb0 data/structure/batches_xb1 \
  data/structure/frictionless_xb0 data/structure/frictionless_xb1)
[ "$got" = "{'default batches': [0.821, 0.818], 'friction 0': [0.878, 0.872]}" ] && ok || bad "fills_structure groups: $got"
# A time limit is not a protocol: the rain poured with max_time_s 10 and with 20 is one line.
got=$(PYTHONPATH=scripts $py -c "
import sys
from hopperplot import readers, fill_figures as ff
d = ff.prepare_fills_structure([readers.read_results(p) for p in sys.argv[1:]], None, {})
print({k: [round(p[1], 3) for p in v] for k, v in d['groups'].items()})" data/structure/batches_xb0 \
  data/structure/rain_xb0 data/structure/rain_xb0.5)
[ "$got" = "{'default batches': [0.821], 'drop 100 mm, pour phi 0.2, band 20 mm': [0.868, 0.83]}" ] && ok ||
  bad "fills_structure groups with two rain limits: $got"
expect 2 "fill folders are drawn without runs" -- "$hopper" plot "$tmp/fill0" "$f" --out "$tmp/err/mixed"
[ ! -e "$tmp/err/mixed" ] && ok || bad "a refused fill-and-run plot wrote $tmp/err/mixed"
# The export itself: one row per grain after the header, the pile values in its comments.
expect 0 "wrote $tmp/exp/pile_structure.csv" -- "$hopper" export structure "$tmp/fill0" --out "$tmp/exp"
rows=$(grep -vc '^#' "$tmp/exp/pile_structure.csv")
grains=$($py -c "import json; print(json.load(open('$tmp/fill0/fill.json'))['grains'])")
[ "$rows" = "$((grains + 1))" ] && ok || bad "pile_structure.csv: $rows lines for $grains grains"
mkdir -p "$tmp/nopile"
expect 2 "neither fill.json nor results.json" -- "$hopper" export structure "$tmp/nopile" --out "$tmp/err/exp"

# --- a clog run (the clog_short golden): P(s) and P(S >= s), the numbers of its results ------
mkdir -p "$tmp/clogrun" && cp data/golden/clog_short/results.json data/golden/clog_short/fields.bin "$tmp/clogrun/"
expect 0 "wrote $tmp/clogrun/avalanche_survival.png (810 x 570 px)" -- "$hopper" plot "$tmp/clogrun"
has_size "$tmp/clogrun/avalanche_sizes.png" "810 570"  # 5.4 x 3.8 in
# What is drawn is what measure/avalanche_stats wrote (no refit): <s> and its interval, the
# survival points, the tail from P(S >= s0) with slope -1/s_tail; a cut interval says so.
drawn_check() {  # drawn_check RESULTS_DIR: prints "ok" or what differs
  PYTHONPATH=scripts $py - "$1" <<'EOF'
import json, sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
from hopperplot import figures, readers
rf = readers.read_results(sys.argv[1])
c = json.load(open(rf.path))["measurements"]["clogging"]
v, sv = c["values"], c["extra"]["survival"]
bad = []
d = figures.prepare_avalanches(rf, figures.Options(), {})
for name, draw in (("sizes", figures.draw_avalanche_sizes), ("survival", figures.draw_avalanche_survival)):
    ax = draw(d, figures.Options()).axes[0]
    art = {a.get_gid(): a for a in ax.get_children() if a.get_gid()}
    label = " ".join(t.get_text() for t in ax.get_legend().get_texts())
    if v.get("mean_size_ci_clamped") and "(cut at 1 grain)" not in label:
        bad.append(f"{name}: a cut interval not said so: {label}")
    if f"{v['mean_size']:.3g}" not in label or f"{v['mean_size_ci_upper']:.3g}" not in label:
        bad.append(f"{name}: <s> or its CI not in the legend: {label}")
    tail = art["tail"]
    x, y = np.asarray(tail.get_xdata(), float), np.asarray(tail.get_ydata(), float)
    slope = np.log(y[-1] / y[0]) / (x[-1] - x[0])
    if abs(x[0] - v["tail_start"]) > 1e-12 or abs(slope + 1 / v["tail_scale"]) > 1e-9:
        bad.append(f"{name}: tail from {x[0]} with slope {slope}, results: s0 {v['tail_start']}, "
                   f"-1/s_tail {-1 / v['tail_scale']}")
    if name == "sizes":
        if abs(art["mean"].get_xdata()[0] - v["mean_size"]) > 1e-12:
            bad.append("sizes: the <s> line is not at mean_size")
        xs = np.asarray(art["mean_ci"].get_xy())[:, 0]
        if abs(xs.min() - v["mean_size_ci_lower"]) > 1e-12 or abs(xs.max() - v["mean_size_ci_upper"]) > 1e-12:
            bad.append(f"sizes: CI band [{xs.min()}, {xs.max()}] is not the results'")
    else:
        pts = art["survival"]  # the errorbar's data line
        px, py_ = np.asarray(pts.get_xdata(), float), np.asarray(pts.get_ydata(), float)
        if list(px) != sv["size"] or np.abs(py_ - np.asarray(sv["probability"])).max() > 1e-15:
            bad.append("survival: the points are not clogging.extra.survival")
        i = sv["size"].index(int(v["tail_start"]))
        if abs(y[0] - sv["probability"][i]) > 1e-15:
            bad.append("survival: the tail does not start at P(S >= s0)")
print("ok" if not bad else "; ".join(bad))
EOF
}
got=$(drawn_check "$tmp/clogrun")
[ "$got" = ok ] && ok || bad "clog run figures: $got"
# An interval cut at 1 grain (measure/avalanche_stats) is drawn as the results give it, and said so.
$py - "$tmp/clogrun/results.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
v = r["measurements"]["clogging"]["values"]
v["mean_size_ci_lower"], v["mean_size_ci_clamped"] = 1.0, 1
json.dump(r, open(sys.argv[1], "w"))
EOF
got=$(drawn_check "$tmp/clogrun")
[ "$got" = ok ] && ok || bad "clog run figures, cut interval: $got"

# --- schema 1 (data/runs/paper_D30/results_v1_dt1us_5s.json): the flow series only ----------
mkdir -p "$tmp/v1run" && cp data/runs/paper_D30/results_v1_dt1us_5s.json "$tmp/v1run/results.json"
expect 0 "skipped fig2_force_map.png: .*schema 1" -- "$hopper" plot "$tmp/v1run/results.json" --out "$tmp/v1"
[ "$(ls "$tmp/v1")" = "flow_series.png" ] && ok || bad "schema 1 wrote: $(ls "$tmp/v1")"

# --- a sweep of fakes: X_B 0, 0.5, 1 x D 10..22 mm (DEM), Box2D at X_B 0.5, one clogged ------
for xb in 0 0.5 1; do
  for d in 10 14 18 22; do fake "$tmp/sweep/x${xb}_d$d" --xb $xb --outlet-mm $d --no-fields; done
done
fake "$tmp/sweep/x0_d8" --xb 0 --outlet-mm 8 --clogged --no-fields
for d in 10 14 18 22; do fake "$tmp/sweep/b2_d$d" --xb 0.5 --outlet-mm $d --engine box2d --c 2.5e5 --no-fields; done
expect 0 "sweep figures only" -- "$hopper" plot "$tmp"/sweep/*/results.json --out "$tmp/sw"
has_size "$tmp/sw/sweep_Q_vs_D.png" "960 660"      # 6.4 x 4.4 in
has_size "$tmp/sw/sweep_Q_vs_XB.png" "960 660"
has_size "$tmp/sw/sweep_key_area_vs_XB.png" "960 930"
has_size "$tmp/sw/sweep_Hc_vs_XB.png" "960 660"
# Replicas (issue 20): a sweep folder's replicas are one point each, with the pooled error.
# The Python rule (sweep_figures.pool) gives the C++ table's point_flow on a committed sweep
# of 3 piles per point, and the figures draw 2 points for its 6 runs, titled as pooled.
got=$(PYTHONPATH=scripts $py - data/validation/replicas_d25 <<'EOF2'
import sys
from hopperplot import plot, readers, sweep_figures as sf
from hopperplot.figures import Options
rows = {}
rfs = [readers.read_results(p) for p in plot.expand([sys.argv[1]], rows)]
bad = []
by_point = {}
for rf in rfs:
    row = rows[str(rf.path.resolve())]
    q = sf.to_point(rf).q
    by_point.setdefault(row["point"], (row["point_flow"], []))[1].append(q)
for name, (pf, qs) in by_point.items():
    m, e, used = sf.pool([q[0] for q in qs], [q[1] for q in qs])
    if abs(m - pf["mean"]) > 1e-9 * abs(m) or abs(e - pf["err"]) > 1e-9 * e or used != pf["error_used"]:
        bad.append(f"{name}: python {m} {e} {used} vs table {pf['mean']} {pf['err']} {pf['error_used']}")
pts = sf.pool_replicas([sf.to_point(rf) for rf in rfs], rows)
d = sf.prepare_q_vs_xb(rfs, Options(), {"points": pts})
title = sf.draw_q_vs_xb(d, Options()).axes[0].get_title()
print("; ".join(bad) or "ok", len(rfs), len(pts), [p.replicas for p in pts], "pooled" in title)
EOF2
)
[ "$got" = "ok 6 2 [3, 3] True" ] && ok || bad "replica pooling in the figures: $got"
# Edge cases of the pool: no value, one without an error, a NaN left out; a clogged replica
# is left out and counted, a lower-bound H_c makes the point a lower bound (the largest).
got=$(PYTHONPATH=scripts $py - data/validation/replicas_d25 <<'EOF2'
import dataclasses, math, sys
from hopperplot import plot, readers, sweep_figures as sf
print(sf.pool([], [])[2], sf.pool([1.0], [float("nan")])[2], sf.pool([1.0, float("nan"), 3.0], [0.1, 0.1, 0.1])[0])
rows = {}
rfs = [readers.read_results(p) for p in plot.expand([sys.argv[1]], rows)]
pts = [sf.to_point(rf) for rf in rfs]
by = {}
for p in pts:
    by.setdefault(rows[str(p.rf.path.resolve())]["point"], []).append(p)
a, b = sorted(by)
rows[str(by[a][2].rf.path.resolve())] = dict(rows[str(by[a][2].rf.path.resolve())], clogged=True)
pts = [dataclasses.replace(p, hc=(150.0 + k, math.nan), hc_at_top=True) if p is by[b][0] else p
       for k, p in enumerate(pts)]
out = {rows[str(p.rf.path.resolve())]["point"]: p for p in sf.pool_replicas(pts, rows)}
va = [q.vn[0] for q in by[a][:2]]
print(out[a].clogged_replicas, abs(out[a].vn[0] - sum(va) / 2) < 1e-12, out[b].hc_at_top, out[b].hc[0] >= 150.0)
EOF2
)
[ "$got" = "$(printf 'none none 2.0\n1 True True True')" ] && ok || bad "pool edge cases: $got"
# Runs without fields give no side-by-side maps, and say why (issue 18).
grep -q "^skipped maps_velocity.png: needs at least two runs with fields (0 have them" <<<"$out" && ok ||
  bad "maps_velocity without fields: $out"
# --- maps side by side: three runs with fields at D 30 mm, one colour bar for all panels ----
for xb in 0 0.5 1; do fake "$tmp/mp/x$xb" --xb $xb --outlet-mm 30; done
expect 0 "wrote .*maps_force.png" -- "$hopper" plot "$tmp"/mp/x* --out "$tmp/mpo" --only maps_velocity,maps_force
has_size "$tmp/mpo/maps_velocity.png" "1590 780"  # 3 panels x 3.2 in + 1 in, 5.2 in high
has_size "$tmp/mpo/maps_force.png" "1590 780"
got=$(PYTHONPATH=scripts $py - "$tmp"/mp/x1 "$tmp"/mp/x0 "$tmp"/mp/x0.5 <<'EOF2'
import sys
from hopperplot import readers, map_panels as mp
from hopperplot.figures import Options
rfs = [readers.read_results(p) for p in sys.argv[1:]]
d = mp.prepare_maps_velocity(rfs, Options(), {})
fig = mp.draw_maps_velocity(d, Options())
order = [float(rf.scene["grains"]["big_mass_fraction"]) for rf, _ in d["runs"]]
ims = [ax.images[0] for ax in fig.axes if ax.images]
same = len({(im.norm.vmin, im.norm.vmax) for im in ims}) == 1
print(order, len(ims), "one scale" if same else "scales differ")
EOF2
)
[ "$got" = "[0.0, 0.5, 1.0] 3 one scale" ] && ok || bad "maps_velocity panels: $got"
# The Beverloo curves are the C++ fits of beverloo.json (one fit, one set of weights);
# Python does not refit. Without the file: no curve, and the figure says so.
fit_check() {
  PYTHONPATH=scripts $py - "$@" <<'EOF'
import sys
from hopperplot import readers, sweep_figures as sf
from hopperplot.figures import Options
rfs = [readers.read_results(p) for p in sys.argv[2:]]
d = sf.prepare_q_vs_d(rfs, Options(), {"points": [sf.to_point(r) for r in rfs]})
for (x_b, gamma, engine), fit in sorted(d["fits"].items()):
    print(f"{x_b:g} {engine} " + ("none" if fit is None else f"{fit.c:.6g} {fit.k:.6f}"))
EOF
}
q_title() {  # the first line of the Q(D) figure's title
  PYTHONPATH=scripts $py -c "
import sys
from hopperplot import readers, sweep_figures as sf
from hopperplot.figures import Options
rfs = [readers.read_results(p) for p in sys.argv[1:]]
d = sf.prepare_q_vs_d(rfs, Options(), {'points': [sf.to_point(r) for r in rfs]})
print(sf.draw_q_vs_d(d, Options()).axes[0].get_title().split(chr(10))[0])" "$@"
}
got=$(fit_check x "$tmp"/sweep/*/results.json | tr '\n' ';')
[ "$got" = "0 dem none;0.5 box2d none;0.5 dem none;1 dem none;" ] && ok || bad "fits without beverloo.json: '$got'"
got=$(q_title "$tmp"/sweep/*/results.json)
[ "$got" = "no beverloo.json beside the runs: no Beverloo fit drawn" ] && ok || bad "Q(D) title without beverloo.json: '$got'"
# A beverloo.json as study/sweep_table.cpp writes it, beside the runs: its fits drawn, by group.
$py - "$tmp/sweep/beverloo.json" <<'EOF'
import json, sys
def fit(engine, x_b, c, k):
    return {"engine": engine, "x_b": x_b, "size_ratio": 1.2, "d_mm": 2.0 * (1 + 0.2 * x_b), "c": c, "c_err": 1e3,
            "k": k, "k_err": 0.02, "cov_c_k": 1.0, "chi2": 2.5, "ndf": 2, "p_value": 0.29, "points": 4,
            "q_unit": "m_S/s", "c_unit": "m_S/s / (sqrt(m/s^2) m^1.5)",
            "excluded": [{"outlet_mm": 8.0, "reason": "clogged"}], "free_exponent": None}
json.dump({"fits": [fit("dem", 0.5, 2.0e5, 1.7), fit("dem", 0.0, 2.1e5, 1.6)]}, open(sys.argv[1], "w"))
EOF
got=$(fit_check x "$tmp"/sweep/x0_d1*/results.json "$tmp"/sweep/x0.5_d1*/results.json "$tmp"/sweep/b2_d1*/results.json | tr '\n' ';')
[ "$got" = "0 dem 210000 1.600000;0.5 box2d none;0.5 dem 200000 1.700000;" ] && ok || bad "beverloo.json fits: '$got'"
got=$(q_title "$tmp"/sweep/x0_d1*/results.json)
[ "$got" = 'Beverloo $Q = C\sqrt{g^*}(D - k\,d_m)^{3/2}$: C++ fit of beverloo.json' ] && ok ||
  bad "Q(D) title with beverloo.json: '$got'"
expect 0 "wrote .*sweep_Q_vs_D.png" -- "$hopper" plot "$tmp"/sweep/x0_d1* "$tmp"/sweep/x0.5_d1* "$tmp"/sweep/b2_d1* \
  --out "$tmp/swj" --only sweep_Q_vs_D
echo '{"fits": [{"engine": "dem", "x_b": 0.5}]}' > "$tmp/sweep/beverloo.json"  # not the C++ writer's
expect 2 "beverloo.json: fits\[0\] lacks or mangles 'size_ratio'" -- "$hopper" plot "$tmp"/sweep/x0_d1* --out "$tmp/err/bj"
rm "$tmp/sweep/beverloo.json"
# One outlet width only: no Q(D) figure, said so; the X_B figures still drawn.
expect 0 "skipped sweep_Q_vs_D.png: needs runs of at least two outlet widths" -- \
  "$hopper" plot "$tmp"/sweep/x*_d14 --out "$tmp/sw14"
[ -f "$tmp/sw14/sweep_Q_vs_XB.png" ] && [ ! -e "$tmp/sw14/sweep_Q_vs_D.png" ] && ok || bad "sweep at one D wrote: $(ls "$tmp/sw14")"
# Default output folder of a sweep: ./plots (here, in a scratch working directory).
mkdir "$tmp/cwd"
(cd "$tmp/cwd" && "$hopper" plot "$tmp"/sweep/x*_d14 --only sweep_Q_vs_XB >/dev/null 2>&1)
[ -f "$tmp/cwd/plots/sweep_Q_vs_XB.png" ] && ok || bad "a sweep's default output is not ./plots"

# A missing fields.bin: the maps are skipped saying so, the other figures drawn.
fake "$tmp/nobin" && rm "$tmp/nobin/fields.bin"
expect 0 "skipped fig2_force_map.png: .*nobin/fields.bin: missing" -- "$hopper" plot "$tmp/nobin" --out "$tmp/nobin_out"
[ -f "$tmp/nobin_out/fig7_key_area_profiles.png" ] && [ ! -e "$tmp/nobin_out/fig5_packing_map.png" ] && ok ||
  bad "missing fields.bin wrote: $(ls "$tmp/nobin_out")"

# --- bad input: exit 2, one line naming the file and what is wrong, nothing written --------
mkdir -p "$tmp/bad"
fake "$tmp/bad/v3" && sed -i 's/"schema_version": 2/"schema_version": 3/' "$tmp/bad/v3/results.json"
fake "$tmp/bad/short" && truncate -s -8 "$tmp/bad/short/fields.bin"
mkdir -p "$tmp/bad/other" && echo '{"schema": "something-else"}' > "$tmp/bad/other/results.json"
mkdir -p "$tmp/bad/binary" && printf '\x89PNG\x00\xff' > "$tmp/bad/binary/results.json"
mkdir -p "$tmp/bad/empty"
echo x > "$tmp/bad/afile"
o="$tmp/err/out"
expect 2 "schema_version 3 is not 1 or 2" -- "$hopper" plot "$tmp/bad/v3" --out "$o"
expect 2 "fields.bin: 230392 bytes, but nx \* ny \* arrays = 40 \* 120 \* 6" -- "$hopper" plot "$tmp/bad/short" --out "$o"
expect 2 "fields.bin: 230392 bytes" -- "$hopper" plot "$tmp/bad/short"  # default output: its own directory
expect 2 "not a hopper-results file" -- "$hopper" plot "$tmp/bad/other" --out "$o"
expect 2 "results.json: not JSON" -- "$hopper" plot "$tmp/bad/binary" --out "$o"
expect 2 "results.json: missing" -- "$hopper" plot "$tmp/bad/empty" --out "$o"
expect 2 "nowhere.json: no such file or directory" -- "$hopper" plot "$tmp/nowhere.json" --out "$o"
expect 2 "not a hopper-results file" -- "$hopper" plot "$tmp/fake" "$tmp/bad/other" --out "$o"  # one bad of several
expect 2 "--only fig8_columns: cannot draw it: .*no \"columns\" measurement" -- \
  "$hopper" plot "$tmp/v1run" --out "$o" --only fig8_columns
expect 2 "--only fig9: no such figure" -- "$hopper" plot "$tmp/fake" --out "$o" --only fig9
expect 2 "--only sweep_Q_vs_D: needs several runs" -- "$hopper" plot "$tmp/fake" --out "$o" --only sweep_Q_vs_D
expect 2 "--only fig2_force_map: needs one run" -- "$hopper" plot "$tmp/fake" "$tmp/fake" --out "$o" --only fig2_force_map
expect 2 "--only sweep_Q_vs_D: cannot draw it" -- "$hopper" plot "$tmp"/sweep/x*_d14 --out "$o" --only sweep_Q_vs_D
expect 2 "--dpi: 5 is outside \[20, 600\]" -- "$hopper" plot "$tmp/fake" --out "$o" --dpi 5
expect 2 "--force-levels: 'ten' is not a comma-separated list" -- "$hopper" plot "$tmp/fake" --out "$o" --force-levels ten
expect 2 "--out: .*afile exists and is not a directory" -- "$hopper" plot "$tmp/fake" --out "$tmp/bad/afile"
expect 2 "run .bash scripts/setup.sh" -- env PYTHONPATH=scripts $py -S -m hopperplot.plot "$tmp/fake" --out "$o"
[ ! -e "$tmp/err" ] && ok || bad "a refused plot wrote: $(find "$tmp/err")"
[ -z "$(find "$tmp/bad" -name '*.png')" ] && ok || bad "a refused plot wrote into a run directory: $(find "$tmp/bad" -name '*.png')"
# --- a clogging study folder (hopper clog-study): its own figures; a malformed one exits 2 ----
mkdir -p "$tmp/study" && cp -r data/golden/clog_short "$tmp/study/dem_xb0_r2.5"
$py - "$tmp/study" <<'PY'
import json, sys
rows = [{"name": "dem_xb0_r2.5", "engine": "dem", "big_mass_fraction": 0.0, "d_over_dm": 2.5, "avalanches": 2,
         "avalanche_sizes": [2, 2], "mean_size": 2.0, "mean_size_ci": [1.0, 3.0], "mean_size_stderr": 0.5}]
json.dump({"rows": rows, "fits": []}, open(sys.argv[1] + "/clogging_study.json", "w"))
# The run's own record to match: two avalanches of one size (the golden's sizes may change).
rf = sys.argv[1] + "/dem_xb0_r2.5/results.json"
r = json.load(open(rf))
ex = r["measurements"]["clogging"]["extra"]
ex["avalanche_sizes"] = [2, 2]
ex.pop("survival", None)
json.dump(r, open(rf, "w"))
PY
expect 0 "wrote $tmp/study_fig/mean_size.png" -- "$hopper" plot "$tmp/study" --out "$tmp/study_fig"
# Two avalanches of the same size: no survival curve to draw, said so.
echo "$out" | grep -q "skipped survival_dem_xb0.png: no data" && ok || bad "survival of one distinct size: $out"
mkdir -p "$tmp/badstudy" && echo '{"rows": [{"name": "x"}]}' > "$tmp/badstudy/clogging_study.json"
expect 2 "badstudy/clogging_study.json: not a clogging study" -- "$hopper" plot "$tmp/badstudy" --out "$tmp/badstudy_fig"
[ ! -e "$tmp/badstudy_fig" ] && ok || bad "a bad study wrote $tmp/badstudy_fig"
expect 2 "are drawn on their own" -- "$hopper" plot "$tmp/study" data/golden/dem_short --out "$tmp/mixed"

finish
