#!/usr/bin/env bash
# `hopper clog-tradeoff` (study/clog_tradeoff.hpp) on the tests' small hopper: 2 settings x
# 1 ratio with a few avalanches write OUT/clog_tradeoff.{md,json,csv} over OUT/dem_E<E>
# folders laid out as `hopper clog-study` writes them; a second call reuses every run (no
# run's files change); --recompute gives the same JSON bytes; bad flags exit 2, write nothing.
set -u
hopper="$1"
cd "$(dirname "$0")/../.."
source tests/harness.sh
scene=tests/scenes/small_hopper.toml
# D/d 2 clogs within a second; clogs looked for every 0.15 s (the contract test's setting).
study=(--ratios 2 --avalanches 3 --cap-s 0.8 --set clog.interval_tau=6 --set clog.transient_s=0.03 --jobs 2 --quiet)
dir=$tmp/ct

# --- bad input: exit 2 naming the flag, nothing written ------------------------------------
bad_flag() {  # PATTERN ARGS...: exit 2, PATTERN in the output, no OUT
  local pat=$1
  shift
  expect 2 "$pat" -- "$hopper" clog-tradeoff "$scene" "${study[@]}" --out "$tmp/bad" "$@"
  [ ! -e "$tmp/bad" ] && ok || bad "a refused clog-tradeoff $* wrote $tmp/bad"
}
bad_flag "--youngs 'abc': not a number" --youngs abc
bad_flag "--youngs -1e9: E must be positive" --youngs 1e9 -1e9
bad_flag "--youngs 1e9: E = 1e+09 Pa is given twice" --youngs 1e9 1e9
bad_flag "outside material.youngs_modulus_pa's range [1000, 1e+13]" --youngs 1e9 1e20
bad_flag "--youngs '1e9/..': not a number" --youngs 1e9/..
bad_flag "--youngs: needs a value" --youngs
bad_flag "--ratios: '0' is not a number > 0" --ratios 0
bad_flag "--mixtures 2: X_B" --mixtures 2
# A refused setting: every setting keeps the scene's fraction of its limit, so a scene past
# its own limit is refused, naming the setting.
bad_flag "time.dt_s: 0.0005 s exceeds the stability limit" --youngs 1e9 3e8 --set time.dt_s=5e-4
bad_flag "--recompute: $tmp/bad holds no clogging trade study" --youngs 1e9 3e8 --recompute

# --- a study: reference 1e9 and a softer 3e8 ------------------------------------------------
expect 0 "cheapest DEM setting within error at every ratio:" -- \
  "$hopper" clog-tradeoff "$scene" "${study[@]}" --youngs 1e9 3e8 --out "$dir"
for f in md json csv; do [ -s "$dir/clog_tradeoff.$f" ] && ok || bad "no $dir/clog_tradeoff.$f"; done
echo "$out" | grep -q "^| dem_E1e9 | dem | 1e+09 | .* | reference |$" && ok || bad "no reference row: $out"
echo "$out" | grep -q "^| dem_E3e8 | dem | 3e+08 | " && ok || bad "no dem_E3e8 row: $out"
# Each folder is a clog-study's: its summary and the run named as clog-study names it.
for s in dem_E1e9 dem_E3e8; do
  [ -s "$dir/$s/clogging_study.json" ] && [ -s "$dir/$s/dem_xb0_r2/results.json" ] && ok ||
    bad "$dir/$s is not a clog-study folder: $(ls "$dir/$s" 2>&1)"
done
# The softer setting's overrides, as its runs resolved them: E, wall E x 0.3, dt at the
# scene's fraction of the limit (1 us x 5.36525 / 3.0572, the limits `hopper check` prints).
for kv in "youngs_modulus_pa = 300000000" "wall_youngs_modulus_pa = 300000000" "dt_s = 1.7549"; do
  grep -q "$kv" "$dir/dem_E3e8/dem_xb0_r2/results.json" && ok || bad "dem_E3e8 did not run with $kv"
done
cp "$dir/clog_tradeoff.json" "$tmp/first.json"
stamps() { find "$dir" -path "*/dem_xb0_r2/*" -type f -printf '%p %T@\n' | sort; }
stamps >"$tmp/stamps1"

# --- rerun: every run reused, the same summary ----------------------------------------------
expect 0 "cheapest DEM setting" -- "$hopper" clog-tradeoff "$scene" "${study[@]}" --youngs 1e9 3e8 --out "$dir"
stamps >"$tmp/stamps2"
cmp -s "$tmp/stamps1" "$tmp/stamps2" && ok || bad "a rerun changed run files: $(diff "$tmp/stamps1" "$tmp/stamps2" | head -5)"
cmp -s "$tmp/first.json" "$dir/clog_tradeoff.json" && ok || bad "a rerun changed clog_tradeoff.json"

# --- --recompute: the same bytes, nothing run -----------------------------------------------
rm "$dir/clog_tradeoff.json"
expect 0 "written: $dir/clog_tradeoff" -- "$hopper" clog-tradeoff "$scene" "${study[@]}" --youngs 1e9 3e8 --out "$dir" --recompute
cmp -s "$tmp/first.json" "$dir/clog_tradeoff.json" && ok || bad "--recompute gave another clog_tradeoff.json"
stamps >"$tmp/stamps3"
cmp -s "$tmp/stamps1" "$tmp/stamps3" && ok || bad "--recompute changed run files"
finish
