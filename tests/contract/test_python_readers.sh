#!/usr/bin/env bash
# Contract: every reader of scripts/hopperplot/readers.py against what the C++ writers
# write today. A real `hopper run` (results.json, fields.bin, snapshots), a second seed
# and `hopper compare --report` of the two (verdict.json, the plot plan and its field
# grids), the tiny sweep made longer (table.json, beverloo.json), a one-run `hopper clog-study`
# (clogging_study.json); each reader's values are checked against the JSON (or CSV, or
# binary) it read, and its refusals against files the writers would not write.
# The trade table (a trade study takes minutes) is the committed data/tradeoff/default.
set -u
hopper=$(realpath "$1")
cd "$(dirname "$0")/../.."
root=$(pwd)
py=/usr/bin/python3
if ! $py -c "import matplotlib, numpy" 2>/dev/null; then
  echo "SKIP: $py lacks matplotlib/numpy (bash scripts/setup.sh)"
  exit 0
fi
source tests/harness.sh
short=(--set run.transient_s=0.05 --set run.duration_s=0.12 --set output.snapshot_interval_s=0.04
       --set output.csv=true --set output.vtp=false --quiet)
"$hopper" run tests/scenes/small_hopper.toml --out "$tmp/run" "${short[@]}" > "$tmp/run.log" 2>&1 && ok ||
  { bad "hopper run failed"; tail -5 "$tmp/run.log"; }
"$hopper" run tests/scenes/small_hopper.toml --out "$tmp/run2" --seed 2 "${short[@]}" > "$tmp/run2.log" 2>&1 && ok ||
  { bad "hopper run --seed 2 failed"; tail -5 "$tmp/run2.log"; }
# compare exits 1 when a metric fails: a verdict either way.
"$hopper" compare "$tmp/run" "$tmp/run2" --report "$tmp/cmp" > "$tmp/cmp.log" 2>&1
rc=$?
[ "$rc" = 0 ] || [ "$rc" = 1 ] && [ -s "$tmp/cmp/verdict.json" ] && ok || { bad "hopper compare exited $rc"; tail -5 "$tmp/cmp.log"; }
# The tiny sweep, 0.3 s long instead of 0.06 s: its runs steady enough for a Beverloo fit.
sed -e "s|^scene = .*|scene = \"$root/tests/scenes/small_hopper.toml\"|" -e 's/"run.duration_s" = .*/"run.duration_s" = 0.3/' \
  tests/sweep/tiny.toml > "$tmp/tiny.toml"
"$hopper" sweep "$tmp/tiny.toml" --out "$tmp/sweep" --quiet > "$tmp/sweep.log" 2>&1 && ok ||
  { bad "hopper sweep failed"; tail -5 "$tmp/sweep.log"; }
"$hopper" clog-study tests/scenes/small_hopper.toml --out "$tmp/clog" --avalanches 2 --cap-s 1.5 --ratios 3 \
  --mixtures 0 --engines box2d --quiet > "$tmp/clog.log" 2>&1 && ok || { bad "hopper clog-study failed"; tail -5 "$tmp/clog.log"; }

HOPPER_ROOT="$root" PYTHONPATH="$root/scripts" $py -W error::DeprecationWarning - "$tmp" <<'EOF'
import json, math, os, shutil, sys, tomllib
from pathlib import Path
import numpy as np
from hopperplot import readers
from hopperplot.readers import PlotInputError

tmp = Path(sys.argv[1])
fails = 0


def check(cond, what):
    global fails
    print(("ok: " if cond else "FAIL: ") + what)
    fails += not cond


def refuses(fn, arg, words, what):
    try:
        fn(arg)
    except PlotInputError as e:
        check(words in str(e) and str(arg) in str(e), f"{what}: {e}")
        return
    check(False, f"{what}: accepted")


def same(a, b):  # JSON values, NaN for null
    return all(math.isnan(x) if y is None else x == y for x, y in zip(a, b))


# --- read_results: a run directory and its results.json --------------------------------------
run = tmp / "run"
j = json.loads((run / "results.json").read_text())
rf = readers.read_results(run)
check(rf.path == run / "results.json" and rf.results == j, "read_results(dir) holds results.json as written")
check(readers.read_results(run / "results.json").results == j, "read_results(file) is the same")
t = tomllib.loads(j["scene"]["resolved_toml"])
h = rf.hopper
check(rf.engine == j["engine"] and rf.schema_version == j["schema_version"] == 2, f"engine {rf.engine}, schema 2")
check((h.width_m, h.outlet_m, h.baffle_height_m, h.small_diameter_m) ==
      tuple(t[a][b] / 1e3 for a, b in (("hopper", "width_mm"), ("hopper", "outlet_mm"), ("hopper", "baffle_height_mm"),
                                       ("grains", "small_diameter_mm"))), "hopper geometry = the resolved scene's")
check(math.isclose(h.g_star_m_s2, t["gravity"]["g_m_s2"] * math.sin(math.radians(t["gravity"]["tilt_deg"]))),
      f"g* = g sin(tilt) = {h.g_star_m_s2:.4g}")
for name in ("outlet_flow", "key_area", "fields", "columns"):
    check(rf.measurement(name) == j["measurements"].get(name), f"measurement {name} as written")

# --- read_fields: the grids of fields.bin, row by row ---------------------------------------
ex = j["measurements"]["fields"]["extra"]
f, why = readers.read_fields(rf)
raw = np.fromfile(run / ex["file"], dtype="<f8").reshape(len(ex["arrays"]), ex["ny"], ex["nx"])
check(f is not None and why == "", f"read_fields: {ex['nx']} x {ex['ny']} cells, arrays {ex['arrays']}")
check((f.nx, f.ny, f.x0_mm, f.y0_mm, f.cell_mm) == (ex["nx"], ex["ny"], ex["x0_mm"], ex["y0_mm"], ex["cell_mm"]),
      "grid = measurements.fields.extra")
check(list(f.arrays) == ex["arrays"] and all(np.array_equal(f.arrays[n], raw[k], equal_nan=True)
                                             for k, n in enumerate(ex["arrays"])), "arrays = fields.bin in order")
phi = f.arrays["packing_fraction"]
check(np.nanmax(phi) <= 1 and np.nanmax(phi) > 0.5, f"packing fraction in (0.5, 1]: max {np.nanmax(phi):.3f}")
check(readers.read_fields(run)[0].nx == f.nx, "read_fields(run dir) reads the same")
check(f.force_scalar == ex["force_scalar"] == "mean_grain_contact",
      f"force map's scalar: {f.force_scalar} (the default, issue 18)")
old_ex = dict(ex)
old_ex.pop("force_scalar")  # results before issue 18 name none: they summed every contact
oldrun = tmp / "old_fields"
shutil.copytree(run, oldrun)
jo = json.loads((oldrun / "results.json").read_text())
jo["measurements"]["fields"]["extra"] = old_ex
(oldrun / "results.json").write_text(json.dumps(jo))
check(readers.read_fields(oldrun)[0].force_scalar == "sum_all_contacts", "older fields: sum_all_contacts")
nobin = tmp / "nobin"
shutil.copytree(run, nobin)
(nobin / ex["file"]).unlink()
f2, why2 = readers.read_fields(nobin)
check(f2 is None and "fields.bin: missing" in why2, f"fields.bin removed: None, '{why2}'")
(nobin / ex["file"]).write_bytes((run / ex["file"]).read_bytes()[:-8])
refuses(readers.read_fields, nobin, "bytes, but nx * ny * arrays", "a short fields.bin")

# --- read_run, read_snapshot: the snapshot CSVs ---------------------------------------------
r = readers.read_run(run)
csvs = sorted((run / "snapshots").glob("snap_*.csv"))
heads = [float(c.read_text().split("\n", 1)[0].split("t_s = ")[1].split(",")[0]) for c in csvs]
check(len(r.snapshot_files) == len(csvs) >= 3 and list(r.snapshot_times_s) == sorted(heads),
      f"read_run: {len(csvs)} snapshots at the times of their headers")
check(np.array_equal(r.t_s, j["t_s"]) and np.array_equal(
    r.flow_rate_ms_per_s, j["measurements"]["outlet_flow"]["series"]["flow_rate"]["values"]), "flow series as written")
check(math.isclose(r.open_time_s, r.snapshot_times_s[0], abs_tol=1e-9),
      f"outlet opened at the first snapshot: {r.open_time_s:.4f} s")
s = readers.read_snapshot(csvs[-1])
rows = np.loadtxt(csvs[-1], delimiter=",", skiprows=2, ndmin=2)
active = rows[rows[:, 3] != 0]
check(len(s.id) == len(active) and np.array_equal(s.x_m, active[:, 4] / 1e3) and
      np.array_equal(s.radius_m, active[:, 9] / 2e3), f"read_snapshot: {len(s.id)} active grains, x and r in m")

# --- read_verdict, read_compare_plan, read_compare_field: hopper compare --------------------
vj = json.loads((tmp / "cmp" / "verdict.json").read_text())
v = readers.read_verdict(tmp / "cmp")
check(v == vj and readers.read_verdict(tmp / "cmp" / "verdict.json") == vj, "read_verdict: verdict.json as written")
judged = [m for m in vj["metrics"] if not m["setting"]]  # settings are counted apart, never judged
n = {k: sum(m["verdict"].lower() == k for m in judged) for k in ("pass", "fail", "info")}
n["settings"] = len(vj["metrics"]) - len(judged)
check(v["counts"] == n and v["overall_pass"] == (n["fail"] == 0 and n["pass"] > 0)
      and v["verdict"] == ("FAIL" if n["fail"] else "PASS" if n["pass"] else "NOTHING JUDGED"),
      f"counts {n}, verdict {v['verdict']}, overall_pass {v['overall_pass']}")
bad_v = tmp / "bad_verdict.json"
bad_v.write_text(json.dumps({**vj, "counts": {**n, "pass": n["pass"] + 1}}))
refuses(readers.read_verdict, bad_v, "do not match", "a verdict whose counts are off")
plan = readers.read_compare_plan(tmp / "cmp" / "compare_plots.json")
check(plan == json.loads((tmp / "cmp" / "compare_plots.json").read_text()), "read_compare_plan: the plan as written")
fields = plan.get("fields", [])
check(len(fields) > 0, f"the plan has {len(fields)} field maps")
for item in fields[:2]:
    a, b, d = readers.read_compare_field(Path(plan["out_dir"]) / item["file"], item["nx"], item["ny"])
    check(a.shape == (item["ny"], item["nx"]) and np.allclose(a - b, d, equal_nan=True),
          f"read_compare_field {item['name']}: A - B = the difference grid")

# --- read_sweep_table, read_beverloo: hopper sweep ------------------------------------------
sweep = tmp / "sweep"
tj = json.loads((sweep / "table.json").read_text())
st = readers.read_sweep_table(sweep)
check(len(st.rows) == len(tj) == 3 and [x["name"] for x in st.rows] == [x["name"] for x in tj],
      f"read_sweep_table: {len(st.rows)} runs, in the table's order")
keys = [k for k in tj[0] if k not in ("dir", "results")]
check(all(x[k] == y[k] for x, y in zip(st.rows, tj) for k in keys), "every other value as written")
check(all(x["results"].resolve() == (sweep / x["name"] / "results.json").resolve() and x["results"].is_file()
          for x in st.rows), "run paths resolve to SWEEP/<name>/results.json")
# Paths relative to the table's folder: resolved beside the table, from any working directory.
moved = tmp / "moved"
shutil.copytree(sweep, moved)
rel = [{**y, "dir": y["name"], "results": y["name"] + "/results.json"} for y in tj]
(moved / "table.json").write_text(json.dumps(rel))
os.chdir("/")
check(all(x["results"] == moved / x["name"] / "results.json" for x in readers.read_sweep_table(moved / "table.json").rows),
      "relative paths resolve against the table's folder")
# A path that is not beside the table but is there from the working directory: as written
# (tables of sweeps run before paths were written relative to the table).
os.chdir(tmp)
(moved / "table.json").write_text(json.dumps([{**y, "dir": "sweep/" + y["name"], "results": f"sweep/{y['name']}/results.json"}
                                              for y in tj]))
check(all(x["results"] == Path(f"sweep/{x['name']}/results.json") and x["results"].is_file()
          for x in readers.read_sweep_table(moved).rows), "a path not beside the table stays as written")
(moved / "table.json").write_text(json.dumps({"rows": tj}))
refuses(readers.read_sweep_table, moved / "table.json", "not a sweep table", "a table that is not a list")
bj_path = sweep / "beverloo.json"
if bj_path.exists():
    bj = json.loads(bj_path.read_text())["fits"]
    src = "the tiny sweep's"
else:  # the tiny sweep's runs too short for a fit: the committed validation sweep's, same writer
    bj_path = Path(os.environ.get("HOPPER_ROOT", "")) / "data/validation/beverloo.json"
    bj = json.loads(bj_path.read_text())["fits"]
    src = "data/validation's"
fits = readers.read_beverloo(bj_path)
check(len(fits) == len(bj) > 0, f"read_beverloo ({src}): {len(fits)} fits")
for b, x in zip(fits, bj):
    check((b.engine, b.x_b, b.size_ratio, b.d_mm, b.c, b.k, b.ndf, b.points) ==
          (x["engine"], x["x_b"], x["size_ratio"], x["d_mm"], x["c"], x["k"], x["ndf"], x["points"]) and
          same((b.c_err, b.k_err, b.cov_c_k, b.chi2), (x["c_err"], x["k_err"], x["cov_c_k"], x["chi2"])) and
          b.excluded == tuple((e["outlet_mm"], e["reason"]) for e in x["excluded"]) and
          b.free_exponent == x["free_exponent"],
          f"fit {b.engine} X_B {b.x_b:g} gamma {b.size_ratio:g}: C {b.c:.4g} +- {b.c_err:.2g}, k {b.k:.3f} as written")
    check(b.matches(x["engine"], x["x_b"], x["size_ratio"]) and not b.matches("other", x["x_b"], x["size_ratio"]),
          "matches its own group only")
    check(b.c > 0 and math.isfinite(b.k), "C > 0, k finite")
(tmp / "bev_bad.json").write_text(json.dumps({"fits": [{k: v for k, v in bj[0].items() if k != "d_mm"}]}))
refuses(readers.read_beverloo, tmp / "bev_bad.json", "'d_mm'", "a fit without d_mm")

# --- read_clogging_study: hopper clog-study -------------------------------------------------
cj = json.loads((tmp / "clog" / "clogging_study.json").read_text())
cs = readers.read_clogging_study(tmp / "clog")
check(len(cs["rows"]) == len(cj["rows"]) == 1, f"read_clogging_study: {len(cs['rows'])} row")
check([{k: v for k, v in x.items() if k != "_root"} for x in cs["rows"]] == cj["rows"] and cs["fits"] == cj["fits"],
      "rows and fits as written")
row = cs["rows"][0]
check(Path(row["_root"]) == tmp / "clog" and (Path(row["_root"]) / row["name"] / "results.json").is_file(),
      f"_root: the study folder holding {row['name']}/results.json")
check(row["engine"] == "box2d" and row["big_mass_fraction"] == 0 and row["d_over_dm"] == 3,
      f"row {row['name']}: box2d, X_B 0, D/d 3")
check(row["avalanches"] >= 1 and len(row["avalanche_sizes"]) == row["avalanches"],
      f"{int(row['avalanches'])} avalanches, their sizes listed")
(tmp / "clog_bad.json").write_text(json.dumps({"rows": [{"name": "x"}]}))
refuses(readers.read_clogging_study, tmp / "clog_bad.json", "not a clogging study", "a row without engine")

# --- read_tradeoff: the committed trade table -----------------------------------------------
trade = Path(os.environ.get("HOPPER_ROOT", "")) / "data/tradeoff/default"
import csv
raw_rows = list(csv.DictReader(open(trade / "tradeoff.csv", newline="")))
tr = readers.read_tradeoff(trade)
check(len(tr) == len(raw_rows) > 0 and all(
    x["setting"] == y["setting"] and x["ok"] == (y["ok"] == "true") and x["pareto"] == (y["pareto"] == "true") and
    x["wall_per_sim_s"] == float(y["wall_per_sim_s"]) and x["flow_dev"] == float(y["flow_dev"]) for x, y in
    zip(tr, raw_rows)), f"read_tradeoff: {len(tr)} settings as written")
check(any(x["pareto"] for x in tr), "the table has a Pareto front")

# --- every reader names the file it cannot read -------------------------------------------
(tmp / "notjson.json").write_text("{")
for fn in (readers.read_results, readers.read_sweep_table, readers.read_beverloo, readers.read_clogging_study,
           readers.read_verdict):
    refuses(fn, tmp / "notjson.json", "not JSON", f"{fn.__name__} of a broken file")
refuses(readers.read_verdict, tmp / "nothing", "no such file", "read_verdict of a missing folder")
print(f"python: {fails} failed")
sys.exit(1 if fails else 0)
EOF
[ $? = 0 ] && ok || bad "reader checks (above)"
finish
