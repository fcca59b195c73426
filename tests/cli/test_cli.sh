#!/usr/bin/env bash
# The command line as a user meets it: exit codes, error messages, files written.
set -u
hopper="$1"
cd "$(dirname "$0")/../.."
source tests/harness.sh
cli_error() {  # cli_error PATTERN -- command...: exit 2, "error: ..." naming PATTERN, then one hint line to --help
  local pat=$1
  shift 2
  out=$("$@" 2>&1)
  rc=$?
  [ "$rc" = 2 ] || { bad "exit $rc (wanted 2): $*"; echo "$out" | tail -3; return; }
  [ "$(echo "$out" | wc -l)" = 2 ] || { bad "not exactly 2 lines from: $*"; echo "$out" | head -5; return; }
  echo "$out" | head -1 | grep -q "^error: " && echo "$out" | head -1 | grep -qF -- "$pat" ||
    { bad "first line lacks 'error: ... $pat' in: $*"; echo "$out"; return; }
  echo "$out" | tail -1 | grep -q -- "--help" || { bad "no hint to --help from: $*"; echo "$out"; return; }
  ok
}
nothing_at() {  # nothing_at PATH WHAT: a refused command left nothing behind
  [ ! -e "$1" ] && ok || bad "$2 left $1 behind"
}

expect 0 "valid (hopper scene)" -- "$hopper" check data/scenes/default.toml
expect 0 "rayleigh_time" -- "$hopper" check data/scenes/paper.toml
printf '[hopper]\nwidth_mm = 100\noutlet_mm = 120\n' > "$tmp/bad.toml"
expect 2 "hopper.outlet_mm: 120 must be smaller than hopper.width_mm" -- "$hopper" check "$tmp/bad.toml"
# Plate friction (physics.md §3.1): mu_p in [0, 2]; spin_friction -1 or in [0, 2]
printf '[plate]\nfriction = 2.5\n' > "$tmp/plate.toml"
expect 2 "plate.toml: plate.friction: 2.5 is out of range: allowed range [0, 2]" -- "$hopper" check "$tmp/plate.toml"
expect 2 "plate.spin_friction: -0.5 must be -1 (plate.friction) or in [0, 2]" -- "$hopper" check data/scenes/default.toml --set plate.spin_friction=-0.5
expect 0 "" -- "$hopper" check data/scenes/default.toml --set plate.friction=0.3 --set plate.spin_friction=0
printf '[time]\ndt_s = 1e-5\n' > "$tmp/dt.toml"
expect 2 "exceeds the stability limit" -- "$hopper" check "$tmp/dt.toml"
expect 2 "exceeds the stability limit" -- "$hopper" run "$tmp/dt.toml" --out "$tmp/dt"
[ ! -e "$tmp/dt/results.json" ] && ok || bad "a refused run wrote results"
expect 2 "unknown key" -- "$hopper" check data/scenes/default.toml --set hopper.nope=1
# The rain's keys (run/pour.cpp): a drop height without a rain, a band thinner than a grain.
expect 2 "fill.drop_height_mm: 20 applies to the rain only: set fill.rain_band_mm > 0" -- "$hopper" check data/scenes/default.toml --set fill.drop_height_mm=20
expect 2 "fill.rain_band_mm: 1 must lie in [" -- "$hopper" check data/scenes/default.toml --set fill.rain_band_mm=1
# The fill's material (physics.md §5): -1 (the material's) or in [0, 2] / [0, 1].
expect 2 "fill.friction: 3 is out of range: allowed range [-1, 2]" -- "$hopper" check data/scenes/default.toml --set fill.friction=3
expect 2 "fill.friction: -0.5 must be -1 (material.friction, material.wall_friction) or in [0, 2]" -- "$hopper" check data/scenes/default.toml --set fill.friction=-0.5
expect 2 "fill.restitution: -0.5 must be -1 (material.restitution) or in [0, 1]" -- "$hopper" check data/scenes/default.toml --set fill.restitution=-0.5
expect 2 "fill.restitution: 1.5 is out of range: allowed range [-1, 1]" -- "$hopper" check data/scenes/default.toml --set fill.restitution=1.5
printf '[fill]\nfriction = "none"\n' > "$tmp/fillmat.toml"
expect 2 "fill.friction: expected a number" -- "$hopper" check "$tmp/fillmat.toml"
expect 2 "fill.restitution: expected a number" -- "$hopper" check data/scenes/default.toml --set fill.restitution=abc
expect 0 "" -- "$hopper" check data/scenes/default.toml --set fill.friction=0 --set fill.restitution=0.9
expect 0 "2 grains" -- "$hopper" run data/scenes/two_grains.toml --out "$tmp/two" --quiet
[ -s "$tmp/two/results.json" ] && ok || bad "no results.json"
ls "$tmp/two/snapshots/"*.vtp >/dev/null 2>&1 && ok || bad "no .vtp snapshots"
ls "$tmp/two/snapshots/"*.csv >/dev/null 2>&1 && ok || bad "no .csv snapshots"
grep -q '"sha256"' "$tmp/two/results.json" && grep -q '"seed"' "$tmp/two/results.json" && ok || bad "results lack hash/seed"
"$hopper" params --markdown | diff -q - docs/scene.md >/dev/null && ok || bad "docs/scene.md is stale: hopper params --markdown > docs/scene.md"

# --- Bad input is refused with exit 2, a message naming the option or key and what is allowed ---
d=data/scenes/default.toml two=data/scenes/two_grains.toml
# 1. CLI11's own parse errors become one clear line plus a hint, exit 2; help and version stay 0.
cli_error "--seed: 'abc' is not an integer in [0, 9007199254740992]" -- "$hopper" check $d --seed abc
cli_error "--seed: '1.5' is not an integer in [0, 9007199254740992]" -- "$hopper" run $two --seed 1.5 --out "$tmp/o"
cli_error "--threads: 0 is outside [1, 256]" -- "$hopper" run $two --threads 0 --out "$tmp/o"
cli_error "--threads: -1 is outside [1, 256]" -- "$hopper" fill $d --threads -1 --out "$tmp/o"
cli_error "--threads: 100000 is outside [1, 256]" -- "$hopper" tradeoff $d --threads 100000 --out "$tmp/o"
cli_error "--threads: 'two' is not an integer in [1, 256]" -- "$hopper" run $two --threads two --out "$tmp/o"
cli_error "--bogus: unknown option" -- "$hopper" check $d --bogus
expect 2 "run 'hopper check --help' for the options" -- "$hopper" check $d --bogus
expect 2 "--engine: unknown option" -- "$hopper" tradeoff $d --engine box2d --out "$tmp/trade_engine"
cli_error "scene: missing (the scene file (TOML) to check)" -- "$hopper" check
cli_error "scene: missing" -- "$hopper" run --out "$tmp/o"
cli_error "--seed: needs a value" -- "$hopper" check $d --seed
cli_error "a command is required" -- "$hopper"
cli_error "'frobnicate' is not a command (one of run, clog, clog-study, fill, check, tradeoff, clog-tradeoff, sweep, export, import, params, movie, plot, compare, paths)" -- "$hopper" frobnicate
cli_error "--markdwn: unknown option" -- "$hopper" params --markdwn
cli_error "--bogus: unknown option (the command comes first" -- "$hopper" --bogus
cli_error "'extra': unexpected argument" -- "$hopper" run $two extra
cli_error "--threads: given more than once" -- "$hopper" run $two --threads 1 --threads 2 --out "$tmp/o"
cli_error "--dt-fractions: 'fast' is not a number > 0" -- "$hopper" tradeoff $d --dt-fractions fast --out "$tmp/o"
expect 0 "Usage" -- "$hopper" --help
expect 0 "Usage" -- "$hopper" run --help
expect 0 "hopper 0." -- "$hopper" --version
# 2. A negative seed is refused with scene.seed's range, not replaced by the scene's seed.
cli_error "--seed: -5 is outside [0, 9007199254740992]" -- "$hopper" run $two --seed -5 --out "$tmp/o"
cli_error "--seed: 9007199254740993 is outside [0, 9007199254740992]" -- "$hopper" check $d --seed 9007199254740993
"$hopper" run $two --seed 0 --quiet --out "$tmp/seed0" >/dev/null 2>&1
grep -q '"seed": 0' "$tmp/seed0/results.json" && ok || bad "--seed 0 was not recorded as seed 0"
# 3. A scene that is a directory, missing or unreadable is refused; an empty one runs the defaults, with a note.
mkdir "$tmp/scenedir"
expect 2 "$tmp/scenedir: is a directory, not a scene file" -- "$hopper" check "$tmp/scenedir"
expect 2 "$tmp/nope.toml: no such file" -- "$hopper" check "$tmp/nope.toml"
expect 2 "/proc/self/mem: cannot read" -- "$hopper" check /proc/self/mem
if [ "$(id -u)" != 0 ]; then  # root reads a mode-000 file; /proc/self/mem above is unreadable even to root
  printf '[hopper]\n' > "$tmp/locked.toml" && chmod 000 "$tmp/locked.toml"
  expect 2 "$tmp/locked.toml: cannot open: Permission denied" -- "$hopper" check "$tmp/locked.toml"
fi
: > "$tmp/empty.toml"
expect 0 "note: $tmp/empty.toml sets no parameters: running the defaults (the paper scene)" -- "$hopper" check "$tmp/empty.toml"
[ "$("$hopper" check $d 2>&1 >/dev/null)" = "" ] && ok || bad "a scene that sets parameters got a note"
# 4. extends: a missing target names the resolved path; a cycle is refused.
printf 'extends = "missing.toml"\n' > "$tmp/ext.toml"
expect 2 "$tmp/ext.toml: extends = \"missing.toml\": file not found (resolved to $tmp/missing.toml)" -- "$hopper" check "$tmp/ext.toml"
printf 'extends = "cb.toml"\n' > "$tmp/ca.toml"
printf 'extends = "ca.toml"\n' > "$tmp/cb.toml"
expect 2 "extends = \"ca.toml\": circular" -- timeout 10 "$hopper" check "$tmp/ca.toml"
# 5. grains_csv rows are read strictly.
csv_scene() {  # csv_scene NAME ROWS...: a free scene whose grains come from NAME.csv
  printf 'x_mm,y_mm,vx_m_s,vy_m_s,omega_rad_s,diameter_mm\n' > "$tmp/$1.csv"
  shift_name=$1; shift
  printf '%s\n' "$@" >> "$tmp/$shift_name.csv"
  printf '[scene]\nkind = "free"\ngrains_csv = "%s.csv"\n[gravity]\ng_m_s2 = 0\n' "$shift_name" > "$tmp/$shift_name.toml"
}
csv_scene extra "0,0,0,0,0,2" "5,0,0,0,0,2,7"
expect 2 "$tmp/extra.csv:3: expected 6 columns (x_mm,y_mm,vx_m_s,vy_m_s,omega_rad_s,diameter_mm), found 7" -- "$hopper" check "$tmp/extra.toml"
csv_scene short "0,0,0,0,2"
expect 2 "$tmp/short.csv:2: expected 6 columns" -- "$hopper" check "$tmp/short.toml"
csv_scene junk "0,0,0,2abc,0,2"
expect 2 "$tmp/junk.csv:2: column vy_m_s: '2abc' is not a number" -- "$hopper" check "$tmp/junk.toml"
csv_scene nan "0,nan,0,0,0,2"
expect 2 "$tmp/nan.csv:2: column y_mm: 'nan' is not a finite number" -- "$hopper" check "$tmp/nan.toml"
csv_scene inf "0,0,0,0,inf,2"
expect 2 "$tmp/inf.csv:2: column omega_rad_s: 'inf' is not a finite number" -- "$hopper" check "$tmp/inf.toml"
csv_scene hole "0,0,0,0,0,2" "" "5,0,0,0,0,2"
expect 2 "$tmp/hole.csv:3: empty row" -- "$hopper" check "$tmp/hole.toml"
csv_scene fine "0,0,0,0,0,2" "5,0,0,0,0,2" ""
expect 0 "valid (free scene)" -- "$hopper" check "$tmp/fine.toml"
# 6. Nothing is written by a refused command: every check runs before the output folder is made.
expect_nothing() {  # expect_nothing OUT PATTERN -- command...: exit 2 naming PATTERN, OUT not created
  local o=$1 pat=$2
  shift 3
  expect 2 "$pat" -- timeout 20 "$@"
  nothing_at "$o" "$*"
}
expect_nothing "$tmp/o1" "--engine: 'bullet' is not one of dem, box2d" -- "$hopper" run $two --engine bullet --out "$tmp/o1"
expect_nothing "$tmp/o2" "--engine: 'bullet' is not one of dem, box2d" -- "$hopper" fill $d --engine bullet --out "$tmp/o2"
expect_nothing "$tmp/o3" "box2d.dt_s" -- "$hopper" run $two --engine box2d --out "$tmp/o3"
# Choices are parsed once where they come in (run/engines.hpp, the scene reader): the message
# names the option or the key and every allowed name.
cli_error "--engine: 'bullet' is not one of dem, box2d" -- "$hopper" export lammps $d --engine bullet --out "$tmp/oe"
nothing_at "$tmp/oe" "export --engine bullet"
cli_error "--emit: 'pbs' is not one of slurm, parallel" -- "$hopper" sweep tests/sweep/tiny.toml --emit pbs --out "$tmp/os"
nothing_at "$tmp/os" "sweep --emit pbs"
expect_nothing "$tmp/oq" "--set: run.target_quantity: 'flow' is not one of outlet_flow.flow_rate|key_area.flow_rate|key_area.packing_fraction|key_area.normal_velocity" -- "$hopper" run $d --set run.target_quantity=flow --out "$tmp/oq"
expect_nothing "$tmp/ou" "clog.unclog: 'shake' is not one of none|remove_arch|kick" -- "$hopper" clog $d --avalanches 2 --set clog.unclog=shake --out "$tmp/ou"
expect_nothing "$tmp/of" "--set: measure.force_scalar: 'median' is not one of mean_grain_contact|sum_all_contacts" -- "$hopper" run $d --set measure.force_scalar=median --out "$tmp/of"
expect_nothing "$tmp/o4" "--pile $tmp/nopile.bin: no such file" -- "$hopper" run $d --pile "$tmp/nopile.bin" --out "$tmp/o4"
expect_nothing "$tmp/o5" "--pile $tmp/scenedir: is a directory, not a pile file" -- "$hopper" run $d --pile "$tmp/scenedir" --out "$tmp/o5"
echo "not a pile" > "$tmp/garbage.bin"
expect_nothing "$tmp/o6" "$tmp/garbage.bin" -- "$hopper" run $d --pile "$tmp/garbage.bin" --out "$tmp/o6"
expect_nothing "$tmp/o7" "--pile: a free scene starts from its grains" -- "$hopper" run $two --pile "$tmp/garbage.bin" --out "$tmp/o7"
expect_nothing "$tmp/o8" "--resume: $tmp/o8/checkpoint.bin: no checkpoint to resume from" -- "$hopper" run $two --resume --out "$tmp/o8"
expect_nothing "$tmp/o9" "scene.kind: fill needs a hopper scene" -- "$hopper" fill $two --out "$tmp/o9"
expect_nothing "$tmp/o10" "exceeds the stability limit" -- "$hopper" fill "$tmp/dt.toml" --out "$tmp/o10"
expect_nothing "$tmp/o11" "unknown key" -- "$hopper" tradeoff $d --set hopper.nope=1 --out "$tmp/o11"
expect_nothing "$tmp/o12" "--pile $tmp/nopile.bin: no such file" -- "$hopper" tradeoff $d --pile "$tmp/nopile.bin" --out "$tmp/o12"
expect_nothing "$tmp/o13" "--recompute: $tmp/o13/tradeoff.json: no trade study to recompute" -- "$hopper" tradeoff $d --recompute --out "$tmp/o13"
# An --out that cannot be a folder is refused at once, before any work (timeout: a fill takes minutes).
: > "$tmp/afile"
expect_nothing "$tmp/afile/sub" "--out $tmp/afile: exists and is not a directory" -- "$hopper" run $d --out "$tmp/afile"
expect_nothing "$tmp/afile/sub" "--out $tmp/afile/sub: $tmp/afile is not a directory" -- "$hopper" fill $d --out "$tmp/afile/sub"
expect_nothing "$tmp/afile/sub" "--out $tmp/afile/sub: $tmp/afile is not a directory" -- "$hopper" tradeoff $d --out "$tmp/afile/sub"
expect 2 "--out /proc/hopper_test/sub: cannot create" -- timeout 20 "$hopper" fill $d --out /proc/hopper_test/sub
expect 2 "--out /sys/hopper_test: cannot create" -- timeout 20 "$hopper" run $d --out /sys/hopper_test
# A read-only mount, made in a private mount namespace (vanishes with it); skipped where not allowed.
mkdir "$tmp/ro"
if unshare -rm sh -c "mount --bind '$tmp/ro' '$tmp/ro' && mount -o remount,bind,ro '$tmp/ro'" 2>/dev/null; then
  expect 2 "--out $tmp/ro/sub: cannot create" -- unshare -rm sh -c \
    "mount --bind '$tmp/ro' '$tmp/ro' && mount -o remount,bind,ro '$tmp/ro' && exec timeout 20 '$hopper' fill $d --out '$tmp/ro/sub'"
else
  echo "skipped: read-only mount (unshare -rm not allowed here)"
fi

# Ctrl-C in every phase: the pour and the settling stop within about a second (exit 130,
# the message says the fill restarts), a run's measurement stops with a checkpoint.
interrupt_after() {  # interrupt_after SECONDS PATTERN -- command...
  local wait=$1 pat=$2
  shift 3
  "$@" > "$tmp/int.log" 2>&1 &
  local pid=$!
  sleep "$wait"
  local t0=$(date +%s%N)
  kill -INT "$pid"
  wait "$pid"
  local rc=$? took_ms=$((($(date +%s%N) - t0) / 1000000))
  [ "$rc" = 130 ] && grep -qF -- "$pat" "$tmp/int.log" && [ "$took_ms" -lt 3000 ] && ok ||
    bad "interrupt ($pat): exit $rc after ${took_ms} ms: $(tail -1 "$tmp/int.log")"
}
interrupt_after 1 "interrupted during the pour" -- "$hopper" fill data/scenes/paper.toml --out "$tmp/int_fill" --quiet
interrupt_after 1 "interrupted during the pour" -- "$hopper" run data/scenes/paper.toml --out "$tmp/int_run" --quiet
"$hopper" fill tests/scenes/small_hopper.toml --out "$tmp/int_pile" --quiet > /dev/null 2>&1
interrupt_after 2 "checkpoint written" -- "$hopper" run tests/scenes/small_hopper.toml --pile "$tmp/int_pile/pile.bin" \
  --set run.duration_s=30 --out "$tmp/int_meas" --quiet
[ -s "$tmp/int_meas/checkpoint.bin" ] && ok || bad "no checkpoint after Ctrl-C in the measurement"
# A checkpoint of the previous format (HOPPER-CHECKPOINT-2: fields without their psi_6 grid)
# is refused on --resume, not misread.
cp -r "$tmp/int_meas" "$tmp/old_ckpt"
printf '2' | dd of="$tmp/old_ckpt/checkpoint.bin" bs=1 seek=18 conv=notrunc 2>/dev/null
expect 2 "not a HOPPER-CHECKPOINT-3 state file (wrong magic or version)" -- "$hopper" run tests/scenes/small_hopper.toml \
  --pile "$tmp/int_pile/pile.bin" --set run.duration_s=30 --out "$tmp/old_ckpt" --resume --quiet

# An outlet narrower than any grain: a flow that never starts is a clog, not a steady flow.
expect 0 "CLOGGED" -- "$hopper" run tests/scenes/small_hopper.toml --pile "$tmp/int_pile/pile.bin" \
  --set hopper.outlet_mm=1 --set run.transient_s=0.02 --set run.duration_s=0.05 --out "$tmp/clog1" --quiet
grep -q '"clogged": 1' "$tmp/clog1/results.json" && grep -q '"steady": false' "$tmp/clog1/results.json" && ok ||
  bad "1 mm outlet not reported as clogged in results.json"
# Issue 22: piles that never settled, windows too short for a clog, one clog verdict, counts.
sh=tests/scenes/small_hopper.toml
expect 2 "$sh: gravity.tilt_deg: 0 must be > 0 in a hopper scene" -- "$hopper" check "$sh" --set gravity.tilt_deg=0
expect 2 "gravity.g_m_s2: 0 must be > 0 in a hopper scene" -- "$hopper" check "$sh" --set gravity.g_m_s2=0
expect_nothing "$tmp/tilt0" "gravity.tilt_deg: 0 must be > 0" -- "$hopper" run "$sh" --set gravity.tilt_deg=0 --out "$tmp/tilt0"
for kv in run.block_count=2.5 clog.avalanches=1.5 fill.grain_count=90.5 box2d.substeps=1.5 \
          neighbor.sort_interval_builds=2.5 measure.key_area_sectors=3.5; do
  expect_nothing "$tmp/frac" "--set: ${kv%%=*}: ${kv#*=} must be an integer" -- "$hopper" run "$sh" --set "$kv" --out "$tmp/frac"
done
printf '[run]\nblock_count = 2.5\n' > "$tmp/frac.toml"
expect 2 "$tmp/frac.toml: run.block_count: 2.5 must be an integer" -- "$hopper" check "$tmp/frac.toml"
# A pile still moving at settle.max_time_s is an error (exit 3, nothing written) unless allowed.
unsettled=(--set settle.max_time_s=0.01 --set settle.ke_threshold=1e-12)
expect 3 "settle.max_time_s: the pile did not settle in 0.01 s: kinetic energy per grain" -- \
  "$hopper" fill "$sh" "${unsettled[@]}" --out "$tmp/unsettled" --quiet
nothing_at "$tmp/unsettled" "an unsettled fill"
expect 0 "going on (settle.allow_unsettled = true)" -- \
  "$hopper" fill "$sh" "${unsettled[@]}" --set settle.allow_unsettled=true --out "$tmp/unsettled_ok" --quiet
# Its pile (settle.allow_unsettled is not in the fill hash) is refused by a run that does not allow it.
expect 3 "the pile did not settle" -- "$hopper" run "$sh" "${unsettled[@]}" --pile "$tmp/unsettled_ok/pile.bin" \
  --out "$tmp/unsettled_run" --quiet
# 0.3 s measured < 20 tau = 0.51 s: no clog can be seen, so no "steady" verdict.
out=$("$hopper" run "$sh" --pile "$tmp/int_pile/pile.bin" --out "$tmp/short" --quiet 2>&1)
echo "$out" | tail -1 | grep -q "too short to detect a clog" && ! echo "$out" | tail -1 | grep -q "steady" &&
  echo "$out" | grep -q "^warning: .*shorter than the clog interval" && ok || bad "short window: $(echo "$out" | tail -2)"
# A 5 mm outlet of small grains clogs for good (clog.unclog = none): CLOGGED on the last line,
# and outlet_flow agrees with the clogging observer.
cl=(--set grains.big_mass_fraction=0 --set hopper.outlet_mm=5 --set clog.interval_tau=6 --set run.transient_s=0.05)
"$hopper" fill "$sh" "${cl[@]}" --out "$tmp/clog_pile" --quiet > /dev/null 2>&1
out=$("$hopper" run "$sh" "${cl[@]}" --pile "$tmp/clog_pile/pile.bin" --set run.duration_s=1 --out "$tmp/clog5" --quiet 2>&1)
echo "$out" | tail -1 | grep -q "CLOGGED (an arch blocked the outlet" && grep -q '"clogged_at_end": 1' "$tmp/clog5/results.json" &&
  grep -q '"clogged": 1' "$tmp/clog5/results.json" && ok || bad "5 mm outlet: $(echo "$out" | tail -1)"
# Issue 23: the summary line names the --set changes against the scene file (file value -> used).
echo "$out" | tail -1 | grep -qF "$sh (--set clog.interval_tau: 20 -> 6, grains.big_mass_fraction: 0.5 -> 0, hopper.outlet_mm: 12 -> 5, run.duration_s: 0.3 -> 1, run.transient_s: 0.1 -> 0.05): " &&
  ok || bad "summary without its overrides: $(echo "$out" | tail -1)"
out=$("$hopper" run "$sh" --pile "$tmp/int_pile/pile.bin" --out "$tmp/plain" --quiet 2>&1)
echo "$out" | tail -1 | grep -q "^$sh: [0-9]* grains" && ok || bad "a run without overrides: $(echo "$out" | tail -1)"
# A documented reduction says so before the run (stderr), and at the end beside the error bar,
# --set on top or not; results.json carries it.
printf 'extends = "%s"\n[reduction]\nof = "%s"\nbias_pct = [-5, -3]\nsource = "NOTES.md"\n[run]\nduration_s = 0.2\n' \
  "$PWD/$sh" "$PWD/$sh" > "$tmp/reduced.toml"
out=$("$hopper" run "$tmp/reduced.toml" --pile "$tmp/int_pile/pile.bin" --set run.transient_s=0.05 --out "$tmp/reduced" --quiet 2>&1)
echo "$out" | grep -qF "note: $tmp/reduced.toml: reduced setting of $PWD/$sh (run.duration_s: 0.3 -> 0.2): measured bias of outlet_flow.flow_rate -5 to -3 % against it; see NOTES.md" &&
  echo "$out" | tail -1 | grep -qE "^$tmp/reduced.toml: reduced setting of $PWD/$sh: outlet_flow.flow_rate measured -5 to -3 % against it = .* this run's error bar" &&
  grep -q '"reduction"' "$tmp/reduced/results.json" && ok || bad "reduced run: $out"
# check: the cost at the cap and, for an adaptive run, at the expected stop, labelled an estimate.
out=$("$hopper" check data/scenes/paper_reduced.toml)
echo "$out" | grep -q "cost on 1 thread at 3e+07 particle-steps/s: .* s at the cap (run.duration_s = 6 s measured)" &&
  echo "$out" | grep -q "adaptive stop (run.target_rel_error = 0.02 on outlet_flow.flow_rate): expected after about 1 s measured, .* s on 1 thread (estimate:" &&
  echo "$out" | grep -q "reduced setting of data/scenes/paper.toml (fill.fill_height_mm: 425 -> 175," && ok || bad "check of the reduced scene: $out"
out=$("$hopper" check "$sh" --set run.target_rel_error=0.01 --set run.duration_s=100 --set run.target_quantity=key_area.packing_fraction)
echo "$out" | grep -q "no estimate of when for this quantity; the cap bounds the cost" &&
  echo "$out" | grep -q "  --set changes run.duration_s: 0.3 -> 100, run.target_quantity: \"outlet_flow.flow_rate\" -> \"key_area.packing_fraction\", run.target_rel_error: 0 -> 0.01" &&
  ok || bad "check, adaptive on phi: $out"
# `hopper clog` ends with the avalanches, <s> and its 95 % CI, the clogging probability per grain.
# (an interval reaching below 1 grain is cut there and says so: measure/avalanche_stats.hpp)
EXPECT_REGEX=1 expect 0 '3 avalanches, <s> = [0-9.]* grains (95 % CI \[[0-9.]*, [0-9.]*\]\(, lower end cut at 1 grain: the t interval reached below\)\?), clogging probability per grain [0-9.e-]* (95 % CI' -- \
  "$hopper" clog "$sh" "${cl[@]}" --set clog.transient_s=0.03 --pile "$tmp/clog_pile/pile.bin" --avalanches 3 --out "$tmp/clog_av" --quiet
finish
