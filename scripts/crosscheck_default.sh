#!/usr/bin/env bash
# The committed cross-checks of the default scene (data/crosscheck/), made by `hopper compare`:
#   default_dem_vs_box2d/  DEM against Box2D, same scene and seed (tolerances: dem_vs_box2d.toml,
#                          the default when the engines differ)
#   default_timestep/      DEM at half the scene's time step against the scene's own
#                          (tolerances: timestep.toml, the default for the same engine and another scene)
# Each report directory keeps REPORT.md, its PNGs and verdict.json. Rerun after new observers
# (key area, fields, columns) land: the reports pick up every new metric by themselves.
# The runs go one after another (about 1.5, 0.5 and 3 minutes on one core of the 2-core VM).
#   bash scripts/crosscheck_default.sh            # uses build/hopper, runs into out/crosscheck
#   HOPPER=path/to/hopper OUT=dir bash scripts/crosscheck_default.sh
set -eu
cd "$(dirname "$0")/.."
hopper=${HOPPER:-build/hopper}
out=${OUT:-out/crosscheck}
scene=data/scenes/default.toml
opts="--quiet --no-snapshots"

# shellcheck disable=SC2086
"$hopper" run "$scene" --out "$out/dem" $opts
# shellcheck disable=SC2086
"$hopper" run "$scene" --out "$out/box2d" --engine box2d $opts
# The scene's time step from the resolved scene the DEM run recorded; half of it, the whole
# protocol (pour and settle included) rerun, so the settled pile's packing is tested too.
half_dt=$(/usr/bin/python3 -c 'import json, sys, tomllib
r = json.load(open(sys.argv[1]))
print(repr(tomllib.loads(r["scene"]["resolved_toml"])["time"]["dt_s"] / 2))' "$out/dem/results.json")
# shellcheck disable=SC2086
"$hopper" run "$scene" --out "$out/dem_half_dt" --set time.dt_s="$half_dt" $opts

report() {  # report DIR -- compare arguments...: exit 1 (a metric out of tolerance) is a result, not an error
  local dir=$1
  shift 2
  rm -rf "$dir"
  rc=0
  "$hopper" compare "$@" --report "$dir" || rc=$?
  [ "$rc" -le 1 ] || exit "$rc"
  rm -f "$dir/compare_plots.json" "$dir"/*.bin  # the plan and field maps: regenerated, not committed
  echo "$dir: exit $rc"
}
report data/crosscheck/default_dem_vs_box2d -- "$out/dem" "$out/box2d"
report data/crosscheck/default_timestep -- "$out/dem_half_dt" "$out/dem" --tolerances data/tolerances/timestep.toml
