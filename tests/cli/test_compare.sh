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
# Two runs: the verdicts rest on their block errors, and the output says so (issue 20).
grep -q "^note: errors: each run's own blocks (one pile, one trajectory each)" <<<"$out" && ok ||
  bad "run-vs-run compare does not say which errors it used: $out"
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
grep -q "note: errors: each run's own blocks" <<<"$out" && bad "a sweep compare given the run-vs-run errors note" || ok

# 6. Issue 23 traps. (a) A set that judges nothing is NOTHING JUDGED, exit 3, not PASS.
printf '[[rule]]\nmatch = "nothing.*"\nmax_z = 3\n' > "$tmp/nothing.toml"
expect 3 "NOTHING JUDGED: 0 pass, 0 fail" -- "$hopper" compare "$tmp/a" "$tmp/a2" --tolerances "$tmp/nothing.toml"
# (b) A golden (tolerances.toml beside results.json) brings its own set by default: a run
# with one scene key changed (another sha256: timestep.toml, which passes 0.1 %) fails it.
mkdir -p "$tmp/gold" && cp "$tmp/a/results.json" "$tmp/gold/"
printf '[[rule]]\nmatch = "outlet_flow.flow_rate"\nkind = "estimate"\nmax_rel = 0\n' > "$tmp/gold/tolerances.toml"
py "$tmp/a/results.json" "$tmp/mu.json" <<'EOF2'
import json, re, sys
r = json.load(open(sys.argv[1]))
r["scene"]["sha256"] = "1" * 64
r["scene"]["resolved_toml"] = re.sub(r"\nfriction = 0.5\n", "\nfriction = 0.495\n", r["scene"]["resolved_toml"])
r["measurements"]["outlet_flow"]["estimates"]["flow_rate"]["mean"] *= 1.001
json.dump(r, open(sys.argv[2], "w"))
EOF2
expect 0 "timestep.toml (default: same engine, scenes differ)" -- "$hopper" compare "$tmp/a" "$tmp/mu.json"
out=$("$hopper" compare "$tmp/gold" "$tmp/mu.json" 2>&1); rc=$?
[ "$rc" = 1 ] && ok || { bad "a run against a golden with its own tolerances.toml: exit $rc (wanted 1)"; echo "$out"; }
# (c) The first line says the set and why; then what differs between the resolved scenes.
[ "$(echo "$out" | head -1)" = "tolerances: $tmp/gold/tolerances.toml (A is a golden: its own tolerances.toml)" ] && ok ||
  { bad "first line is not the golden's set and why"; echo "$out" | head -2; }
[ "$(echo "$out" | sed -n 2p)" = "differs: material.friction: 0.5 vs 0.495" ] && ok ||
  { bad "second line does not name the changed scene key"; echo "$out" | head -3; }
expect 0 "differs: nothing (resolved scenes, engines, seeds, threads, builds equal)" -- "$hopper" compare "$tmp/a" "$tmp/a2"
expect 0 "differs: engine: dem vs box2d" -- "$hopper" compare "$tmp/a" "$tmp/box.json"
# (d, e) Settings are listed apart and never judged; numbers derived from the clogging
# statistics (a CI's bound 0.94 against 5.6) are not judged by their relative difference.
py "$tmp/a/results.json" "$tmp/clogA.json" "$tmp/clogB.json" <<'EOF2'
import json, sys
r = json.load(open(sys.argv[1]))
c = r["measurements"].setdefault("clogging", {"estimates": {}, "values": {}, "profiles": {}, "series": {}, "extra": {}})
c.setdefault("values", {}).update({"unclog_retries": 2, "tail_start": 10, "mean_size_ci_lower": 0.94})
json.dump(r, open(sys.argv[2], "w"))
c["values"].update({"unclog_retries": 0, "tail_start": 8, "mean_size_ci_lower": 5.6})
r["engine"] = "box2d"
json.dump(r, open(sys.argv[3], "w"))
EOF2
out=$("$hopper" compare "$tmp/clogA.json" "$tmp/clogB.json" 2>&1); rc=$?
[ "$rc" = 0 ] && ok || { bad "settings or a derived CI bound judged: exit $rc"; echo "$out" | grep FAIL; }
settings=$(echo "$out" | sed -n '/^settings (inputs, bookkeeping; not judged): /,/^PASS/p')  # wrapped at 120 columns
echo "$settings" | grep -q "clogging.tail_start 10 vs 8;" && echo "$settings" | grep -q "clogging.unclog_retries 2 vs 0" &&
  ok || { bad "settings not listed apart"; echo "$out"; }
echo "$out" | grep -qE "^clogging.(unclog_retries|tail_start) " && { bad "a setting is a table row"; echo "$out"; } || ok
echo "$out" | grep -qE "^clogging.mean_size_ci_lower .* info \(derived\)" && ok || { bad "the CI bound is not info (derived)"; echo "$out"; }
# (g) The terminal output fits 120 columns and names each metric once.
out=$("$hopper" compare "$tmp/a" "$tmp/box.json" 2>&1)
[ "$(echo "$out" | awk 'length > 120' | wc -l)" = 0 ] && ok || { bad "lines over 120 columns"; echo "$out" | awk 'length > 120'; }
dups=$(echo "$out" | sed -n '/^metric /,/^\(PASS\|FAIL\|NOTHING\)/p' | awk -F'  ' '{print $1}' | sort | uniq -d)
[ -z "$dups" ] && ok || bad "metrics named twice in the table: $dups"

finish
