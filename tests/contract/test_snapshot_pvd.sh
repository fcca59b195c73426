#!/usr/bin/env bash
# Contract: the ParaView collection of a run's .vtp series (snapshots/snapshots.pvd,
# run/snapshot_files.cpp) read back with VTK (Debian's python3-vtk9): one DataSet per
# .vtp, in order, at the simulated times of the snapshots; each .vtp, read by
# vtkXMLPolyDataReader, has one point per grain with the grain data. A run resumed from its
# checkpoint rewrites the snapshots after it: the collection stays complete, no duplicates.
# (python3-vtk9 9.1 does not wrap vtkXMLCollectionReader, so the .pvd itself is parsed as
# XML: it is the Collection format that reader and ParaView read.)
set -u
hopper=$(realpath "$1")
cd "$(dirname "$0")/../.."
py=/usr/bin/python3
if ! $py -c "import vtkmodules.vtkIOXML" 2>/dev/null; then
  echo "SKIP: $py lacks VTK (python3-vtk9; bash scripts/setup.sh)"
  exit 0
fi
source tests/harness.sh
args=(--set run.transient_s=0.05 --set output.snapshot_interval_s=0.02 --set output.checkpoint_interval_s=0.04
      --set output.vtp=true --set output.csv=true --quiet)
"$hopper" run tests/scenes/small_hopper.toml --out "$tmp/run" --set run.duration_s=0.1 "${args[@]}" > "$tmp/run.log" 2>&1 &&
  ok || { bad "hopper run failed"; tail -5 "$tmp/run.log"; }
[ -s "$tmp/run/snapshots/snapshots.pvd" ] && ok || bad "no snapshots/snapshots.pvd"
check() {  # check RUN_DIR LABEL: the collection against the .vtp and .csv files
  $py - "$1" "$2" <<'EOF'
import json, sys, xml.etree.ElementTree as ET
from pathlib import Path
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

run, label = Path(sys.argv[1]), sys.argv[2]
fails = 0
def check(cond, what):
    global fails
    print(("ok: " if cond else "FAIL: ") + f"{label}: {what}")
    fails += not cond

root = ET.parse(run / "snapshots" / "snapshots.pvd").getroot()
check(root.tag == "VTKFile" and root.get("type") == "Collection", "a VTK Collection file")
sets = root.findall("./Collection/DataSet")
files = [d.get("file") for d in sets]
times = [float(d.get("timestep")) for d in sets]
vtps = sorted(p.name for p in (run / "snapshots").glob("snap_*.vtp"))
check(files == vtps, f"{len(files)} DataSets, one per .vtp, in order, none twice ({len(set(files))} distinct)")
check(all(b > a for a, b in zip(times, times[1:])), f"times increase: {times}")
csv_t = [float((run / "snapshots" / f.replace(".vtp", ".csv")).read_text().split("\n", 1)[0].split("t_s = ")[1]
               .split(",")[0]) for f in files]
check(all(abs(a - b) <= 1e-9 * max(1.0, abs(b)) for a, b in zip(times, csv_t)), "times = the snapshots' own t_s")
check(len(times) >= 2 and all(abs((b - a) - 0.02) < 1e-6 for a, b in zip(times, times[1:])), "0.02 s apart, none missing")
res = json.loads((run / "results.json").read_text())
listed = sorted(Path(p).name for p in res.get("snapshots", []) if p.endswith(".vtp"))
check(listed == vtps, "results.json lists the same .vtp files")
for f in (files[0], files[-1]):
    r = vtkXMLPolyDataReader()
    r.SetFileName(str(run / "snapshots" / f))
    r.Update()
    pd = r.GetOutput()
    rows = (run / "snapshots" / f.replace(".vtp", ".csv")).read_text().strip().split("\n")[2:]
    n = pd.GetNumberOfPoints()
    check(n == len(rows) == res["grains"], f"{f}: {n} points = {len(rows)} grains of its CSV = results' {res['grains']}")
    rad = pd.GetPointData().GetArray("radius")
    first = rows[0].split(",")
    check(rad is not None and abs(rad.GetValue(0) - float(first[9]) / 2e3) < 1e-12 and
          abs(pd.GetPoint(0)[0] - float(first[4]) / 1e3) < 1e-12, f"{f}: grain 0's radius and x as in its CSV")
sys.exit(1 if fails else 0)
EOF
}
check "$tmp/run" "run" && ok || bad "the collection of the run (above)"
# Killed (as by a crash) when a .vtp is newer than the last checkpoint: --resume writes the
# snapshots after the checkpoint again; the collection lists each once, the series complete.
setsid "$hopper" run tests/scenes/small_hopper.toml --out "$tmp/kill" --set run.duration_s=0.4 "${args[@]}" \
  > "$tmp/kill.log" 2>&1 &
pid=$!
killed=0
for _ in $(seq 1 6000); do
  v=$(ls -t "$tmp"/kill/snapshots/*.vtp 2>/dev/null | head -1)
  if [ -f "$tmp/kill/checkpoint.bin" ] && [ -n "$v" ] && [ "$v" -nt "$tmp/kill/checkpoint.bin" ]; then
    kill -KILL -- -"$pid" && killed=1
    break
  fi
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.01
done
wait "$pid" 2>/dev/null
[ "$killed" = 1 ] && [ ! -e "$tmp/kill/results.json" ] && ok || bad "the run ended before a .vtp followed a checkpoint"
after=$(ls "$tmp"/kill/snapshots/*.vtp | wc -l)
"$hopper" run tests/scenes/small_hopper.toml --out "$tmp/kill" --set run.duration_s=0.4 "${args[@]}" --resume \
  > "$tmp/resume.log" 2>&1 && ok || { bad "hopper run --resume failed"; tail -5 "$tmp/resume.log"; }
check "$tmp/kill" "resumed (killed after $after snapshots)" && ok || bad "the collection after --resume (above)"
n=$(grep -c "<DataSet " "$tmp/kill/snapshots/snapshots.pvd")
[ "$n" -gt "$after" ] && [ "$n" -ge 20 ] && ok || bad "resumed collection: $n DataSets (killed after $after; 0.45 s at 0.02 s)"
finish
