#!/usr/bin/env bash
# The command line as a user meets it: exit codes, error messages, files written.
set -u
hopper="$1"
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }
expect() {  # expect CODE PATTERN -- command...
  local code=$1 pat=$2
  shift 3
  out=$("$@" 2>&1)
  rc=$?
  [ "$rc" = "$code" ] || { bad "exit $rc (wanted $code): $*"; echo "$out" | tail -3; return; }
  echo "$out" | grep -q -- "$pat" || { bad "no '$pat' in output of: $*"; echo "$out" | tail -3; return; }
  ok
}

expect 0 "valid (hopper scene)" -- "$hopper" check data/scenes/default.toml
expect 0 "rayleigh_time" -- "$hopper" check data/scenes/paper.toml
printf '[hopper]\nwidth_mm = 100\noutlet_mm = 120\n' > "$tmp/bad.toml"
expect 2 "hopper.outlet_mm: 120 must be smaller than hopper.width_mm" -- "$hopper" check "$tmp/bad.toml"
printf '[time]\ndt_s = 1e-5\n' > "$tmp/dt.toml"
expect 2 "exceeds the stability limit" -- "$hopper" check "$tmp/dt.toml"
expect 2 "exceeds the stability limit" -- "$hopper" run "$tmp/dt.toml" --out "$tmp/dt"
[ ! -e "$tmp/dt/results.json" ] && ok || bad "a refused run wrote results"
expect 2 "unknown key" -- "$hopper" check data/scenes/default.toml --set hopper.nope=1
expect 0 "2 grains" -- "$hopper" run data/scenes/two_grains.toml --out "$tmp/two" --quiet
[ -s "$tmp/two/results.json" ] && ok || bad "no results.json"
ls "$tmp/two/snapshots/"*.vtp >/dev/null 2>&1 && ok || bad "no .vtp snapshots"
ls "$tmp/two/snapshots/"*.csv >/dev/null 2>&1 && ok || bad "no .csv snapshots"
grep -q '"sha256"' "$tmp/two/results.json" && grep -q '"seed"' "$tmp/two/results.json" && ok || bad "results lack hash/seed"
"$hopper" params --markdown | diff -q - docs/scene.md >/dev/null && ok || bad "docs/scene.md is stale: hopper params --markdown > docs/scene.md"
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
