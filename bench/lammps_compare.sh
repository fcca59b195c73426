#!/usr/bin/env bash
# Side-by-side timing of our DEM engine and LAMMPS (GRANULAR package) on the SAME dense
# 2D pile, contact law, walls, time step, skin and step count, both measured in this
# run, one core each. Also checks that the two agree (kinetic energies and centre of
# mass after the run, total mass) and measures LAMMPS's restitution for the mapped
# damping. Writes data/bench/lammps_compare_<machine>.txt. Model mapping: bench/README.md.
#
#   bench/lammps_compare.sh [steps]       (default 20000)
#   BENCH_MACHINE=name, BENCH_SCENE=path, BENCH_SET="a.b=v ..." as for whole_run.sh
set -euo pipefail
cd "$(dirname "$0")/.."

steps=${1:-20000}
machine=${BENCH_MACHINE:-$(hostname -s)}
scene=${BENCH_SCENE:-data/scenes/paper.toml}
sets=()
for kv in ${BENCH_SET:-}; do sets+=(--set "$kv"); done

# 1. LAMMPS: Debian's package (29 Sep 2021 stable, update 2, in Debian 12), if missing.
lmp_bin=$(command -v lmp || command -v lmp_serial || command -v lmp_mpi || true)
if [ -z "$lmp_bin" ]; then
  echo "lammps_compare: installing Debian's lammps package" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends lammps >/dev/null
  lmp_bin=$(command -v lmp || command -v lmp_serial || command -v lmp_mpi)
fi
[ -x /usr/bin/time ] || { echo "lammps_compare: /usr/bin/time (GNU time) is needed" >&2; exit 2; }
# Open MPI refuses root unless told; one rank and one OpenMP thread: per-core timing.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self OMP_NUM_THREADS=1
help=$("$lmp_bin" -h 2>&1 || true)
lmp_version=$(echo "$help" | grep -m1 -o "Simulator - .*" | sed 's/^Simulator - //' || true)
for style in granular wall/gran wall/gran/region nve/sphere enforce2d; do
  echo "$help" | grep -qw -- "$style" || { echo "lammps_compare: $lmp_bin lacks style $style (GRANULAR package)" >&2; exit 2; }
done

# 2. Our build, the pile and the LAMMPS input for it.
bash scripts/build.sh >/dev/null
bin=$PWD/build/bench/hopper_bench_run
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" "$scene" "${sets[@]}" --steps "$steps" --write-lammps "$tmp/lmp" --no-run >"$tmp/pile.json"

# 3. Restitution of LAMMPS's damping, head-on, two small grains, no gravity: with the
#    mapped tsuji coefficient, and with e itself given to tsuji (the naive mapping).
restitution() {  # $1: "mapped", or the e to give damping tsuji instead of the mapped one
  local dir=$tmp/rest_$1 line
  mkdir -p "$dir"
  line=$(grep '^pair_coeff' "$tmp/lmp/in.dense")
  [ "$1" = mapped ] || line=$(echo "$line" | awk -v e="$1" '{$6 = e; print}')
  cat >"$dir/in.rest" <<EOF
units si
dimension 2
atom_style sphere
atom_modify map array
boundary f f p
comm_modify vel yes
region box block -0.01 0.01 -0.01 0.01 -0.001 0.001 units box
create_box 1 box
create_atoms 1 single -0.00101 0 0 units box
create_atoms 1 single 0.00101 0 0 units box
set atom * diameter $small_d
set atom * mass $small_m
set atom 1 vx 0.1
set atom 2 vx -0.1
neighbor 0.0004 bin
pair_style granular
$line
fix integ all nve/sphere disc
fix twod all enforce2d
timestep 1e-7
run 20000
variable e equal (vx[2]-vx[1])/0.2
print "\${e}" file e.txt
EOF
  (cd "$dir" && "$lmp_bin" -in in.rest -log none -screen none -nocite && cat e.txt)
}
read -r small_d small_m e_scene < <(python3 -c "
import json; j = json.load(open('$tmp/pile.json'))['lammps']; print(j['small_diameter_m'], j['small_mass_kg'], j['restitution'])")
e_mapped=$(restitution mapped)
e_naive=$(restitution "$e_scene")

# 4. Timings: ours, LAMMPS, ours again (the machine may be shared: two of ours bracket LAMMPS).
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
run_ours() {
  OMP_NUM_THREADS=1 /usr/bin/time -v -o "$tmp/time_ours_$1.txt" \
    nice -n 5 "$bin" "$scene" "${sets[@]}" --steps "$steps" --threads 1 >"$tmp/ours_$1.json"
}
echo "lammps_compare: ours, $steps steps ..." >&2
run_ours 1
echo "lammps_compare: LAMMPS, $steps steps ..." >&2
(cd "$tmp/lmp" && /usr/bin/time -v -o "$tmp/time_lmp.txt" \
  nice -n 5 "$lmp_bin" -in in.dense -var steps "$steps" -log log.lammps -screen none -nocite)
echo "lammps_compare: ours again ..." >&2
run_ours 2
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

mkdir -p data/bench
out=data/bench/lammps_compare_$machine.txt
python3 - "$tmp" "$steps" >"$tmp/report.txt" <<EOF
import json, re, sys
tmp, steps = sys.argv[1], int(sys.argv[2])
def rss(path):
    return int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(path).read()).group(1)) / 1024
pile = json.load(open(f"{tmp}/pile.json"))
ours = [json.load(open(f"{tmp}/ours_{k}.json")) for k in (1, 2)]
log = open(f"{tmp}/lmp/log.lammps").read()
m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", log)
loop, procs, lsteps, latoms = float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))
mass = float(re.search(r"LAMMPS_TOTAL_MASS_KG ([0-9.eE+-]+)", log).group(1))
builds = int(re.search(r"Neighbor list builds = (\d+)", log).group(1))
thermo = re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s*$", log, re.M)
last = thermo[-1]
ket, ker, ycm = float(last[2]), float(last[3]), float(last[4])
sections = {}
for name in ("Pair", "Neigh", "Comm", "Output", "Modify", "Other"):
    s = re.search(rf"^{name}\s+\|.*\|\s*([0-9.]+)\s*$", log, re.M)  # the %total column
    if s: sections[name] = float(s.group(1))
lmp_ps = latoms * lsteps / loop / procs
cpu_use = float(re.search(r"([0-9.]+)% CPU use", log).group(1)) / 100  # of the loop's wall time
lmp_cps = lmp_ps / cpu_use
our_ps = [o["particle_steps_per_s"] for o in ours]
our_mean = sum(our_ps) / len(our_ps)
o = ours[0]
rel = lambda a, b: abs(a - b) / max(abs(a), abs(b), 1e-300)
print(f"LAMMPS vs our DEM engine: the same dense pile, contact law, walls, dt, skin; {steps} steps")
print(f"machine: $machine ($(hostname -s)); $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc --all) cores")
print(f"date: $(date -u +%Y-%m-%dT%H:%M:%SZ); ours: {o['version']}; LAMMPS: $lmp_version ($lmp_bin)")
print(f"load average before: $load_before; after: $load_after (a shared machine slows both)")
print(f"scene: {o['scene']} ${BENCH_SET:-}; {o['grains']} grains ({o['n_small']} small, {o['n_big']} big), "
      f"pile packing {o['pile_packing']:.3f}, outlet open at step 0")
print()
print("particle-steps/s per core (1 MPI rank / 1 thread):")
print(f"  LAMMPS        {lmp_ps:12.4g}   loop {loop:.3f} s, {latoms} atoms, {builds} neighbour builds, "
      f"peak RSS {rss(f'{tmp}/time_lmp.txt'):.1f} MB")
if sections:
    print("                 LAMMPS time: " + ", ".join(f"{k} {v:.0f}%" for k, v in sections.items()) +
          " (Modify: walls, integrator, gravity, enforce2d)")
for k, (oo, ps) in enumerate(zip(ours, our_ps)):
    print(f"  ours (run {k + 1})  {ps:12.4g}   loop {oo['wall_s']:.3f} s, {oo['grains']} grains, "
          f"{oo['list_builds']} neighbour builds, peak RSS {rss(f'{tmp}/time_ours_{k + 1}.txt'):.1f} MB")
print(f"  ratio ours / LAMMPS: {our_mean / lmp_ps:.2f} (mean of our two runs; {our_ps[0] / lmp_ps:.2f} and "
      f"{our_ps[1] / lmp_ps:.2f})")
our_cps = [oo["particle_steps_per_cpu_s"] for oo in ours]
print(f"per CPU-second (what each would do with a core to itself; LAMMPS: {100 * cpu_use:.0f}% CPU use):")
print(f"  LAMMPS {lmp_cps:.4g}, ours {our_cps[0]:.4g} and {our_cps[1]:.4g}, "
      f"ratio {sum(our_cps) / len(our_cps) / lmp_cps:.2f}")
print()
print("agreement after the run (same start; chaotic divergence grows with the step count):")
print(f"  total mass, kg        ours {o['total_mass_kg']:.12g}  LAMMPS {mass:.12g}  rel. diff {rel(o['total_mass_kg'], mass):.1e}")
print(f"  translational KE, J   ours {o['ke_trans_j']:.10g}  LAMMPS {ket:.10g}  rel. diff {rel(o['ke_trans_j'], ket):.1e}")
print(f"  rotational KE, J      ours {o['ke_rot_j']:.10g}  LAMMPS {ker:.10g}  rel. diff {rel(o['ke_rot_j'], ker):.1e}")
print(f"  centre of mass y, m   ours {o['y_cm_m']:.10g}  LAMMPS {ycm:.10g}  diff {abs(o['y_cm_m'] - ycm):.2e} m")
lm = pile["lammps"]
print()
print("contact-law mapping (bench/README.md): pair_style granular, hertz kn = (4/3)E*, tangential mindlin "
      "kt = 8G*, damping tsuji")
print(f"  kn = {lm['kn_pa']:.6g} Pa, kt = {lm['kt_pa']:.6g} Pa, x_gammat = {lm['xgammat']:.6f}, "
      f"tsuji alpha = {lm['tsuji_alpha']:.6f} -> tsuji e = {lm['tsuji_e']:.6f}")
print(f"  LAMMPS head-on restitution of two small grains at 0.2 m/s (ours: the scene's e = {lm['restitution']:g}):")
print(f"    tsuji e = {lm['tsuji_e']:.6f} (mapped) -> measured {float('$e_mapped'):.4f}")
print(f"    tsuji e = {lm['restitution']:g} (the scene's e, unchanged) -> measured {float('$e_naive'):.4f}")
EOF
cp "$tmp/report.txt" "$out"
cat "$out"
echo "lammps_compare: wrote $out" >&2
