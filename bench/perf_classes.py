"""perf_classes.py: classes a `perf report --no-children --sort dso,sym -g none` of one run
(stdin) into the parts of a step, for bench/small_scenes.sh.
  perf_classes.py SCENE SIDE ROUND "USER SYS" STEPS   -> one line: SCENE SIDE ROUND us/step class=share ...
  perf_classes.py --summary < lines                   -> medians and ranges per scene and side
Contact work is what scales with the grains and pairs (pair pass, gather + wall contacts +
kick, drift); the rest is what a step costs besides: neighbour lists, the step loop itself
(recycling, sanity checks), the OpenMP runtime and the kernel time it causes, allocation,
and the run loop's samples and observers (every other symbol of the binary)."""
import re
import statistics
import sys

CLASSES = [  # (class, pattern on "dso symbol"), first match wins
    ("contact", r"pass<|run_law|pair_pass|pair_forces|gather_and_kick|drift_and_kick|hertz_mindlin|over_grains"),
    ("lists", r"NeighborBuilder|rebuild_lists|CellGrid|neighbor|sort_grains"),
    ("step", r"DemEngine::advance|step_once|recycle|check_sanity|stop_requested"),
    ("omp", r"libgomp|\[kernel"),  # libgomp and the kernel time of its futex calls (and page faults)
    ("alloc", r"malloc|_int_free|_int_malloc|cfree|operator new|operator delete|free$"),
    ("setup", r"dense_pile|build_dense|deposit|bench::|read_pile|load_pile|toml|scene_reader|read_scene|hypot|atan2|"
              r"TimerResolution|^ld-linux|_dl_"),
    ("samples", r"^hopper "),  # the binary's other symbols: the run loop, snapshots, observers
]
ORDER = ["contact", "lists", "step", "omp", "alloc", "samples", "setup", "other"]


def classify(stream):
    shares = dict.fromkeys(ORDER, 0.0)
    for line in stream:
        m = re.match(r"\s*([0-9.]+)%\s+(\S+)\s+\[[.k]\]\s+(.*)", line)
        if not m:
            continue
        pct, dso, sym = float(m.group(1)), m.group(2), m.group(3).strip()
        key = f"{dso} {sym}"
        if dso == "[kernel.kallsyms]":
            key = "[kernel " + sym
        cls = next((c for c, p in CLASSES if re.search(p, key)), "other")
        if dso.startswith("hopper") and cls == "other":
            cls = "samples"
        shares[cls] += pct
    return shares


if sys.argv[1] == "--summary":
    rows = {}
    for line in sys.stdin:
        f = line.split()
        rows.setdefault((f[0], f[1]), []).append(f)
    for (scene, side), fs in sorted(rows.items(), key=lambda kv: (int(kv[0][0]), kv[0][1])):
        us = [float(f[3]) for f in fs]
        parts = {}
        for f in fs:
            for kv in f[4:]:
                k, v = kv.split("=")
                parts.setdefault(k, []).append(float(v))
        fixed = [100 - c for c in parts["contact"]]
        print(f"{scene:>5} grains {side}: {statistics.median(us):.3g} us/step ({min(us):.3g}-{max(us):.3g}), "
              f"outside contact work {statistics.median(fixed):.0f} % ({min(fixed):.0f}-{max(fixed):.0f}); "
              + ", ".join(f"{k} {statistics.median(v):.1f}" for k, v in parts.items()))
    sys.exit(0)

scene, side, rnd, cpu, steps = sys.argv[1:6]
shares = classify(sys.stdin)
total = sum(shares.values())
setup = shares.pop("setup")
loop = total - setup  # the step loop's samples: what a step costs
user, sys_ = (float(x) for x in cpu.split())
# CPU time of the process less its start-up (pile building, scene reading), by sample share.
us = (user + sys_) * 1e6 / float(steps) * (loop / total if total else 1)
print(f"{scene} {side} {rnd} {us:.4g} " + " ".join(f"{k}={100 * v / loop:.1f}" for k, v in shares.items()))
