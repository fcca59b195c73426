#!/usr/bin/env bash
# `hopper compare` as a user meets it: two runs of the same tiny scene are bit-identical
# (exit 0, every difference exactly 0, the regression set chosen); a copy with one
# estimate moved by 10 sigma fails naming it (exit 1); the default set follows engines
# and scene hashes; bad input exits 2 with one line naming the file.
set -u
hopper="$1"
cd "$(dirname "$0")/../.."
source tests/harness.sh
one_line_error() {  # one_line_error PATTERN -- command...: exit 2, a single "error: ..." line naming PATTERN
  local pat=$1
  shift 2
  out=$("$@" 2>&1 >/dev/null)
  rc=$?
  [ "$rc" = 2 ] || { bad "exit $rc (wanted 2): $*"; echo "$out" | tail -3; return; }
  [ "$(echo "$out" | wc -l)" = 1 ] && echo "$out" | grep -q "^error: " && echo "$out" | grep -qF -- "$pat" ||
    { bad "stderr is not one 'error: ... $pat' line: $*"; echo "$out"; return; }
  ok
}
py() { /usr/bin/python3 - "$@"; }

# A 150-grain hopper that fills and drains in seconds (tests/test_util.hpp small_hopper).
tiny="--quiet --no-snapshots --set fill.grain_count=150 --set hopper.width_mm=24 --set hopper.height_mm=60
      --set hopper.baffle_height_mm=8 --set hopper.outlet_mm=12 --set fill.fill_height_mm=45
      --set run.transient_s=0.1 --set run.duration_s=0.3 --set run.block_count=6
      --set measure.fields=false"  # results.json alone (no fields.bin sidecar) can be copied and edited below
# shellcheck disable=SC2086
"$hopper" run data/scenes/default.toml --out "$tmp/a" $tiny >/dev/null || bad "tiny run a failed"
# shellcheck disable=SC2086
"$hopper" run data/scenes/default.toml --out "$tmp/a2" $tiny >/dev/null || bad "tiny run a2 failed"

# 1. The same scene and seed twice: the regression set, exit 0, every difference exactly 0.
expect 0 "data/tolerances/regression.toml (default: same engine and scene sha256)" -- \
  "$hopper" compare "$tmp/a" "$tmp/a2" --report "$tmp/rep"
expect 0 "PASS:" -- "$hopper" compare "$tmp/a/results.json" "$tmp/a"
py "$tmp/rep/verdict.json" <<'EOF' && ok || bad "a run against its twin: a difference is not exactly 0"
import json, sys
v = json.load(open(sys.argv[1]))
assert v["overall_pass"] is True, v["counts"]
assert v["metrics"], "no metrics"
for m in v["metrics"]:
    for k in ("difference", "rms", "max_abs", "relative"):
        assert m[k] in (0, None), (m["name"], k, m[k])
    assert m["verdict"] in ("PASS", "info"), (m["name"], m["reason"])  # info: NaN in both, too few avalanches
names = {m["name"] for m in v["metrics"]}
assert {"outlet_flow.flow_rate", "bulk_packing.packing_fraction"} <= names, names
EOF
[ -s "$tmp/rep/REPORT.md" ] && grep -q "outlet_flow.flow_rate" "$tmp/rep/REPORT.md" && ok || bad "no REPORT.md"
[ -s "$tmp/rep/series_outlet_flow_flow_rate.png" ] && ok || bad "no flow-rate overlay PNG"
grep -qF "(series_outlet_flow_flow_rate.png)" "$tmp/rep/REPORT.md" && ok || bad "REPORT.md does not link the PNG"

# 2. One estimate moved by 10 of its standard errors: exit 1, the metric named as FAIL.
py "$tmp/a/results.json" "$tmp/moved.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
e = r["measurements"]["outlet_flow"]["estimates"]["flow_rate"]
e["mean"] += 10 * e["stderr"]
json.dump(r, open(sys.argv[2], "w"))
EOF
out=$("$hopper" compare "$tmp/a" "$tmp/moved.json" 2>&1)
rc=$?
[ "$rc" = 1 ] && ok || bad "moved by 10 sigma: exit $rc (wanted 1)"
echo "$out" | grep -E "^outlet_flow.flow_rate .*FAIL \(\|z\| 7.07 > 3\)" >/dev/null && ok ||
  { bad "the moved estimate is not named as FAIL |z| 7.07"; echo "$out"; }
[ "$(echo "$out" | grep -c "FAIL (")" = 1 ] && ok || bad "more than the moved metric failed"

# 3. The default set follows the provenance; --tolerances overrides it.
py "$tmp/a/results.json" "$tmp/box.json" "$tmp/dt.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
r["engine"] = "box2d"
json.dump(r, open(sys.argv[2], "w"))
r["engine"] = "dem"
r["scene"]["sha256"] = "0" * 64
json.dump(r, open(sys.argv[3], "w"))
EOF
expect 0 "dem_vs_box2d.toml (default: the engines differ)" -- "$hopper" compare "$tmp/a" "$tmp/box.json"
expect 0 "timestep.toml (default: same engine, scenes differ)" -- "$hopper" compare "$tmp/a" "$tmp/dt.json"
expect 1 "tolerances: data/tolerances/regression.toml" -- \
  "$hopper" compare "$tmp/a" "$tmp/moved.json" --tolerances data/tolerances/regression.toml

# 4. Bad input: exit 2, one line naming the file.
one_line_error "$tmp/nope: no such file or directory" -- "$hopper" compare "$tmp/a" "$tmp/nope"
echo '{ not json' > "$tmp/broken.json"
one_line_error "$tmp/broken.json: not valid JSON" -- "$hopper" compare "$tmp/a" "$tmp/broken.json"
echo '{"schema": "hopper-results", "schema_version": 9}' > "$tmp/future.json"
one_line_error "$tmp/future.json: schema_version 9" -- "$hopper" compare "$tmp/future.json" "$tmp/a"
echo '{"schema": "other"}' > "$tmp/other.json"
one_line_error "$tmp/other.json: not a hopper results file" -- "$hopper" compare "$tmp/a" "$tmp/other.json"
py "$tmp/a/results.json" "$tmp/empty.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
r["measurements"] = {}
json.dump(r, open(sys.argv[2], "w"))
EOF
one_line_error "nothing in common to compare" -- "$hopper" compare "$tmp/a" "$tmp/empty.json"
printf '[[rule]]\nmatch = "*"\nmax_sigma = 3\n' > "$tmp/bad.toml"
one_line_error "$tmp/bad.toml: rule[1].max_sigma: unknown key (allowed: match, kind," -- \
  "$hopper" compare "$tmp/a" "$tmp/a2" --tolerances "$tmp/bad.toml"
printf '[[rule]]\nmatch = "outlet_flow"\nmax_z = 3\n' > "$tmp/pattern.toml"
one_line_error "rule[1].match: 'outlet_flow' matches no metric" -- \
  "$hopper" compare "$tmp/a" "$tmp/a2" --tolerances "$tmp/pattern.toml"
one_line_error "$tmp/none.toml: no such tolerance file" -- "$hopper" compare "$tmp/a" "$tmp/a2" --tolerances "$tmp/none.toml"
mkdir -p "$tmp/sweep" && echo '[{"name": "r", "dir": "../a"}]' > "$tmp/sweep/table.json"
one_line_error "cannot be compared with the single run" -- "$hopper" compare "$tmp/sweep" "$tmp/a"
touch "$tmp/file"
one_line_error "--report $tmp/file: exists and is not a directory" -- "$hopper" compare "$tmp/a" "$tmp/a2" --report "$tmp/file"
expect 2 "b: missing" -- "$hopper" compare "$tmp/a"

# 5. Two sweeps row by row (a one-row table against itself).
expect 0 "r/outlet_flow.flow_rate" -- "$hopper" compare "$tmp/sweep" "$tmp/sweep"

finish
