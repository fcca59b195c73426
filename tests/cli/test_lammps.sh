#!/usr/bin/env bash
# `hopper export lammps` / `hopper import lammps` as a user meets them (docs/lammps.md):
# the deck and data file of a 40-grain hopper, bad dump folders refused with exit 2
# naming the file, and, when LAMMPS (`lmp`) is installed, a few hundred LAMMPS steps of
# the exported deck imported back into an ordinary results.json. Without lmp the round
# trip is skipped with a message (CI installs only scripts/setup.sh's packages, and
# lammps is not among them: docs/lammps.md).
set -u
hopper="$1"
cd "$(dirname "$0")/../.."
source tests/harness.sh

# 40 grains in a narrow hopper; samples every 50 steps, 100 steps of transient, 300 measured.
cat >"$tmp/tiny.toml" <<'TOML'
[hopper]
width_mm = 16
height_mm = 40
baffle_height_mm = 6
outlet_mm = 8
[fill]
grain_count = 40
[run]
transient_s = 1e-4
duration_s = 3e-4
sample_interval_s = 5e-5
block_count = 3
[recycle]
check_interval_s = 5e-5
[output]
snapshot_interval_s = 0
TOML
expect 0 "40 grains; wrote" -- "$hopper" export lammps "$tmp/tiny.toml" --out "$tmp/exp" --quiet
for f in in.hopper data.hopper pile.bin fill.json; do [ -f "$tmp/exp/$f" ] && ok || bad "export wrote no $f"; done
grep -q "^40 atoms" "$tmp/exp/data.hopper" && ok || bad "data.hopper: not 40 atoms"
grep -q "^run 400$" "$tmp/exp/in.hopper" && ok || bad "in.hopper: not 'run 400'"
grep -q "^dump snap all custom 50 dump/dump.\*.txt id type x y vx vy radius omegaz fx fy$" "$tmp/exp/in.hopper" &&
  ok || bad "in.hopper: dump line"
# From the saved pile: the same grains.
expect 0 "40 grains; wrote" -- "$hopper" export lammps "$tmp/tiny.toml" --pile "$tmp/exp/pile.bin" --out "$tmp/exp2" --quiet
cmp -s <(tail -n +2 "$tmp/exp/data.hopper") <(tail -n +2 "$tmp/exp2/data.hopper") && ok || bad "--pile: another data file than the fill's"
expect 2 "needs a hopper scene" -- "$hopper" export lammps data/scenes/two_grains.toml --out "$tmp/free"
expect 2 "is not translated to LAMMPS; both must be 0" -- "$hopper" export lammps data/scenes/default.toml --set plate.friction=0.2 --out "$tmp/plate"
[ ! -e "$tmp/free" ] && ok || bad "refused export left $tmp/free"
expect 2 "export --help" -- "$hopper" export vasp "$tmp/tiny.toml" --out "$tmp/x"

# Import: bad dump folders exit 2 naming the file.
expect 2 "not a folder of LAMMPS dumps" -- "$hopper" import lammps "$tmp/nowhere" --scene "$tmp/tiny.toml" --out "$tmp/imp"
mkdir -p "$tmp/bad"
printf 'ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff pp pp\n0 1\n0 1\n0 1\nITEM: ATOMS id type x y vx vy radius\n1 1 0.008 nan 0 0 0.001\n' >"$tmp/bad/dump.0.txt"
cp "$tmp/bad/dump.0.txt" "$tmp/bad/dump.50.txt"
expect 2 "dump.0.txt:10: y = \"nan\" is not a finite number" -- "$hopper" import lammps "$tmp/bad" --scene "$tmp/tiny.toml" --out "$tmp/imp"
printf 'ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff pp pp\n0 1\n0 1\n0 1\nITEM: ATOMS id type x y vy radius\n' >"$tmp/bad/dump.0.txt"
expect 2 "dump.0.txt:9: column \"vx\" missing" -- "$hopper" import lammps "$tmp/bad" --scene "$tmp/tiny.toml" --out "$tmp/imp"
[ ! -e "$tmp/imp" ] && ok || bad "refused import left $tmp/imp"

# The round trip through LAMMPS.
lmp_bin=$(command -v lmp || command -v lmp_serial || true)
if [ -z "$lmp_bin" ]; then
  echo "SKIP: LAMMPS round trip (no lmp; apt-get install lammps to run it)"
else
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self OMP_NUM_THREADS=1
  if (cd "$tmp/exp" && "$lmp_bin" -in in.hopper -log log.lammps -screen none -nocite); then ok; else
    bad "lmp failed on the exported deck"; tail -5 "$tmp/exp/log.lammps"
  fi
  n=$(ls "$tmp/exp/dump" | wc -l)
  [ "$n" = 9 ] && ok || bad "LAMMPS wrote $n dumps (wanted 9: steps 0, 50, ..., 400)"
  expect 0 "40 grains, LAMMPS" -- "$hopper" import lammps "$tmp/exp/dump" --scene "$tmp/tiny.toml" --out "$tmp/imp"
  /usr/bin/python3 - "$tmp/imp/results.json" "$tmp/exp/data.hopper" <<'PY' && ok || bad "imported results.json"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["engine"] == "lammps", r["engine"]
assert r["version"].startswith("LAMMPS ") and "20" in r["version"], r["version"]
assert r["grains"] == 40, r["grains"]
assert len(r["t_s"]) == 6, r["t_s"]                       # 300 measured steps / 50
assert abs(r["t_s"][0] - 3 * 5e-5) < 1e-12, r["t_s"][0]   # the first measured sample ends at step 150
m = r["measurements"]
assert len(m["outlet_flow"]["series"]["flow_rate"]["values"]) == 6
assert m["bulk_packing"]["values"]["packing_fraction"] > 0.5
ke = m["kinetic_energy"]["series"]["kinetic_energy"]["values"]
assert all(k >= 0 for k in ke) and max(ke) > 0
assert r["fill"]["grains_small"] + r["fill"]["grains_big"] == 40
PY
fi

finish
