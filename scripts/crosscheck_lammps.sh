#!/usr/bin/env bash
# Ours vs LAMMPS on the same scene, pile, contact law and time step (docs/lammps.md,
# data/crosscheck/lammps/REPORT.md). For each case: our pile (`hopper fill`, once per
# mixture), the LAMMPS deck of it (`hopper export lammps`), LAMMPS on one core, its dumps
# measured by our observers (`hopper import lammps`), then our own run from the same pile
# (`hopper run --pile`); ONE simulation at a time. Keeps the two results.json per case in
# data/crosscheck/lammps/CASE/ and writes comparison.md there (flow rates, ratio, z).
#
#   scripts/crosscheck_lammps.sh CASE...      (CASE: default, paper_mono_D20, paper_xb05_D30, ...; all: every case)
#   scripts/crosscheck_lammps.sh recompare    (no simulation: compare.txt and comparison.md of every committed case)
#   WORK=dir (default out/crosscheck_lammps): piles, decks, dumps (deleted after import), run folders
set -euo pipefail
cd "$(dirname "$0")/.."
hopper=${HOPPER:-build/hopper}
work=${WORK:-out/crosscheck_lammps}
dest=data/crosscheck/lammps

# `recompare`: no simulation; `hopper compare` and the table again for every committed case
# (its ours/lammps.results.json), e.g. after compare's output changed.
if [ "${1:-}" = recompare ]; then
  for d in "$dest"/*/; do
    [ -f "$d/ours.results.json" ] && [ -f "$d/lammps.results.json" ] || continue
    "$hopper" compare "$d/ours.results.json" "$d/lammps.results.json" >"$d/compare.txt" 2>&1 || [ $? -le 1 ] || exit 2
    /usr/bin/python3 scripts/crosscheck_table.py "${d%/}" >"$d/comparison.md"
    echo "$(basename "$d"): $(tail -1 "$d/compare.txt")"
  done
  exit 0
fi
lmp_bin=$(command -v lmp || command -v lmp_serial || true)
if [ -z "$lmp_bin" ]; then  # Debian 12's package: LAMMPS 29 Sep 2021 update 2 (GRANULAR included)
  echo "crosscheck_lammps: installing Debian's lammps package" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends lammps >/dev/null
  lmp_bin=$(command -v lmp)
fi
# Open MPI refuses root unless told; one rank, one thread.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self OMP_NUM_THREADS=1

# The common settings: dt = 2.5 us (0.16 t_R, under the 0.2 t_R stability limit; the trade
# study data/tradeoff/REPORT.md finds the flow rate within its error bar up to 0.2 t_R),
# the same in both codes. Paper geometry (W 100, Hb 25 mm, D swept) with a reduced fill:
# H 160 mm, fill 120 mm (about a hopper width of pile above the baffles), 0.3 s transient,
# 0.8 s measured.
common="time.dt_s=2.5e-6"
paper="hopper.height_mm=160 fill.fill_height_mm=120 run.transient_s=0.3 run.duration_s=0.8 run.block_count=8"
case_args() {  # -> scene, mixture tag, overrides; CASE_long: the same with 2.0 s measured
  case $1 in
    *_long) echo "$(case_args "${1%_long}") run.duration_s=2.0 run.block_count=10" ;;
    *_seed2) read -r sc mix rest < <(case_args "${1%_seed2}"); echo "$sc ${mix}_seed2 $rest scene.seed=2" ;;  # another pile
    default) echo "data/scenes/default.toml xb05 $common" ;;
    # the first 20 ms after the opening, sampled every ms: how long the two codes stay together
    short) echo "data/scenes/default.toml xb05 $common run.transient_s=0 run.duration_s=0.02 run.sample_interval_s=0.001 run.block_count=4" ;;
    paper_mono_D*) echo "data/scenes/paper.toml mono $common $paper grains.big_mass_fraction=0 hopper.outlet_mm=${1#paper_mono_D}" ;;
    paper_xb05_D*) echo "data/scenes/paper.toml xb05 $common $paper grains.big_mass_fraction=0.5 hopper.outlet_mm=${1#paper_xb05_D}" ;;
    *) echo "crosscheck_lammps: unknown case $1" >&2; exit 2 ;;
  esac
}
cases=("$@")
[ "${1:-}" = all ] && cases=(default paper_mono_D20 paper_mono_D25 paper_mono_D30 paper_xb05_D20 paper_xb05_D25 paper_xb05_D30)
[ ${#cases[@]} -gt 0 ] || { echo "usage: $0 CASE... | all" >&2; exit 2; }

for c in "${cases[@]}"; do
  read -r scene mix rest < <(case_args "$c")
  sets=()
  for kv in $rest; do sets+=(--set "$kv"); done
  # The pile does not depend on the outlet: one per (scene, mixture).
  pile_dir=$work/piles/$(basename "$scene" .toml)_$mix
  if [ ! -f "$pile_dir/pile.bin" ]; then
    echo "== $c: fill -> $pile_dir" >&2
    /usr/bin/time -f "fill wall %e s" "$hopper" fill "$scene" "${sets[@]}" --out "$pile_dir" --quiet
  fi
  d=$work/$c
  rm -rf "$d"
  echo "== $c: export + LAMMPS" >&2
  "$hopper" export lammps "$scene" "${sets[@]}" --pile "$pile_dir/pile.bin" --out "$d/lammps" --quiet
  (cd "$d/lammps" && /usr/bin/time -f "LAMMPS wall %e s, peak RSS %M kB" "$lmp_bin" -in in.hopper -log log.lammps \
     -screen none -nocite)
  "$hopper" import lammps "$d/lammps/dump" --scene "$scene" "${sets[@]}" --out "$d/lammps_run"
  du -sh "$d/lammps/dump" >&2
  rm -rf "$d/lammps/dump"
  echo "== $c: ours" >&2
  "$hopper" run "$scene" "${sets[@]}" --pile "$pile_dir/pile.bin" --out "$d/ours" --no-snapshots --quiet
  mkdir -p "$dest/$c"
  cp "$d/ours/results.json" "$dest/$c/ours.results.json"
  cp "$d/lammps_run/results.json" "$dest/$c/lammps.results.json"
  cp "$d/lammps/in.hopper" "$dest/$c/in.hopper"
  grep -E "^(Loop time|LAMMPS \()" "$d/lammps/log.lammps" >"$dest/$c/lammps_log_summary.txt" || true
  {
    echo "$hopper $(printf '%q ' fill "$scene" "${sets[@]}" --out "$pile_dir")"
    echo "$hopper $(printf '%q ' export lammps "$scene" "${sets[@]}" --pile "$pile_dir/pile.bin" --out "$d/lammps")"
    echo "(cd $d/lammps && lmp -in in.hopper -log log.lammps -screen none -nocite)"
    echo "$hopper $(printf '%q ' import lammps "$d/lammps/dump" --scene "$scene" "${sets[@]}" --out "$d/lammps_run")"
    echo "$hopper $(printf '%q ' run "$scene" "${sets[@]}" --pile "$pile_dir/pile.bin" --out "$d/ours" --no-snapshots)"
  } >"$dest/$c/commands.txt"
  if "$hopper" --help 2>/dev/null | grep -qw compare; then  # `hopper compare` (issue 10): every shared metric
    "$hopper" compare "$dest/$c/ours.results.json" "$dest/$c/lammps.results.json" >"$dest/$c/compare.txt" 2>&1 || true
  fi
  /usr/bin/python3 scripts/crosscheck_table.py "$dest/$c" >"$dest/$c/comparison.md"
  cat "$dest/$c/comparison.md"
done
