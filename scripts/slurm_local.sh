#!/usr/bin/env bash
# Runs the files of `hopper sweep --emit slurm` through a real single-node Slurm (Debian 12's
# slurm-wlm + munge) on this machine: the tiny sweep, emitted in one folder and submitted from
# another (its table checked), then a run that needs several times its time limit (sent TERM
# ahead of it, requeued, resumed; its results.json checked bit for bit against an
# uninterrupted run of it):
#   HOPPER=build/hopper bash scripts/slurm_local.sh [--keep]
# The second part: SLURM_LOCAL_LIMIT (the runs' --time, default 1 minute),
# SLURM_LOCAL_LEAD_S (the signal's lead, default 20 s), SLURM_LOCAL_RUN_S (the run's
# simulated duration, default 3 s: about 2-3 minutes here); SLURM_LOCAL_LIMIT=0 skips it.
# Everything Slurm writes (slurm.conf, state, spool, logs, the sweep) goes to $SLURM_LOCAL_DIR
# (default /tmp/hopper-slurm); the daemons and clients find the config through SLURM_CONF, so
# /etc/slurm is not touched. Needs root (daemons as root, no systemd). --keep leaves them up.
# On a busy machine run it under `nice -n 19`: the jobs inherit slurmd's nice value.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
keep=0; [ "${1:-}" = --keep ] && keep=1
d=${SLURM_LOCAL_DIR:-/tmp/hopper-slurm}
hopper=$(realpath -m "${HOPPER:-build/hopper}")
export HOPPER=$hopper  # absolute: submit.sh is run from another folder
[ -x "$hopper" ] || { echo "slurm_local: FAIL: no hopper binary at $hopper (HOPPER=path)"; exit 1; }
[ "$(id -u)" = 0 ] || { echo "slurm_local: FAIL: needs root (it starts munged, slurmctld, slurmd)"; exit 1; }

bash scripts/setup.sh slurm-wlm munge
host=$(hostname -s)
mem=$(awk '/MemTotal/ {print int($2 / 1024)}' /proc/meminfo)  # as slurmd -C counts it: more would drain the node
for p in slurmd slurmctld munged; do  # left by an earlier --keep run (they would hold the ports)
  [ -s "$d/$p.pid" ] && kill "$(cat "$d/$p.pid")" 2>/dev/null && sleep 1 || true
done
rm -rf "$d/state" "$d/spool" "$d/sweep" "$d"/slurm*.log; mkdir -p "$d/state" "$d/spool"  # not all of $d: it may be user-given
export SLURM_CONF=$d/slurm.conf
# No accounting database; cgroup-free (no delegated cgroup tree in a container): linuxproc tracks jobs.
# Dependencies as Slurm's defaults: no DependencyParameters=kill_invalid_depend (submit.sh asks
# for it per job), so a failed pile job must not leave the runs pending forever here either.
cat > "$SLURM_CONF" <<EOF
ClusterName=hopper-local
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/slurmctld.log
SlurmdLogFile=$d/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MailProg=/bin/true
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=$host CPUs=$(nproc) RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

started=()
stop() {
  [ "$keep" = 1 ] && { echo "slurm_local: --keep: daemons left running (SLURM_CONF=$SLURM_CONF)"; return; }
  for p in slurmd slurmctld munged; do  # only those this script started
    case " ${started[*]:-} " in *" $p "*) [ -s "$d/$p.pid" ] && kill "$(cat "$d/$p.pid")" 2>/dev/null || true ;; esac
  done
}
trap stop EXIT
fail() { echo "slurm_local: FAIL: $1"; shift; for log in "$@"; do echo "--- last lines of $log"; tail -15 "$log" 2>/dev/null; done; exit 1; }

# munged: reuse a running one (its socket answers), else start one as the munge user.
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  [ -s /etc/munge/munge.key ] || mungekey --create 2>/dev/null || create-munge-key
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  chown munge:munge /run/munge /var/log/munge /var/lib/munge /etc/munge/munge.key
  runuser -u munge -- munged --pid-file=/run/munge/munged.pid || fail "munged did not start" /var/log/munge/munged.log
  ln -sf /run/munge/munged.pid "$d/munged.pid"; started+=(munged)
  sleep 1
  munge -n | unmunge >/dev/null || fail "munge credentials do not round-trip" /var/log/munge/munged.log
fi
slurmctld || fail "slurmctld did not start" "$d/slurmctld.log"; started+=(slurmctld)
slurmd || fail "slurmd did not start" "$d/slurmd.log"; started+=(slurmd)
for _ in $(seq 1 60); do  # until the node registers idle
  [ "$(sinfo -h -n "$host" -o %t 2>/dev/null)" = idle ] && break
  sleep 1
done
[ "$(sinfo -h -n "$host" -o %t 2>/dev/null)" = idle ] ||
  fail "node $host not idle: $(sinfo -h -N -o '%N %t %E' 2>&1)" "$d/slurmctld.log" "$d/slurmd.log"
echo "slurm_local: $(sinfo -V) up: $(sinfo -h -N -o '%N %t, %c CPUs, %m MB')"

# The sweep of tests/sweep/test_sweep.sh: one shared pile, 3 runs, the merge.
sed "s|^scene = .*|scene = \"$root/tests/scenes/small_hopper.toml\"|" "$root/tests/sweep/tiny.toml" > "$d/tiny.toml"
rm -rf "$d/emitted" "$d/limit" "$d/limit_ref"
"$hopper" sweep "$d/tiny.toml" --out "$d/emitted" --emit slurm || fail "hopper sweep --emit slurm"
mv "$d/emitted" "$d/sweep"  # the folder is moved after it is written, as to a cluster
wait_queue() {  # wait_queue SECONDS: until no job is queued or running
  local t0=$(date +%s)
  for _ in $(seq 1 "$1"); do
    [ -z "$(squeue -h -o %i)" ] && break
    sleep 1
  done
  [ -z "$(squeue -h -o %i)" ] && echo "slurm_local: queue empty after $(($(date +%s) - t0)) s" ||
    fail "jobs still queued: $(squeue -h -o '%i %j %t %r' | tr '\n' ';')" "$d/slurmctld.log" "$d/slurmd.log"
  scontrol -o show job | awk '{ for (i = 1; i <= NF; i++) { split($i, kv, "="); f[kv[1]] = kv[2] }
    print "  job " f["JobId"] (f["ArrayTaskId"] != "" ? " (array " f["ArrayJobId"] "_" f["ArrayTaskId"] ")" : "") " " f["JobName"] ": " f["JobState"] ", exit " f["ExitCode"] ", " f["RunTime"] ", restarts " f["Restarts"]; delete f }' | sort -k2n
}
(cd /; bash "$d/sweep/submit.sh") || fail "submit.sh" "$d/slurmctld.log"  # from elsewhere: it must cd itself
wait_queue "${SLURM_LOCAL_TIMEOUT:-300}"
python3 - "$d/sweep/table.json" <<'PY' || fail "table $d/sweep/table.json (the runs' logs: $d/sweep/*/log.txt)" "$d"/sweep/slurm-*.out
import json, sys
t = json.load(open(sys.argv[1]))
assert len(t) == 3, f"{len(t)} rows, not 3"
for r in t:
    assert r["ok"] and (r["flow_mS_per_s"] or 0) > 0, r
    print(f"  {r['name']}: Q = {r['flow_mS_per_s']:.4g}")
PY
echo "slurm_local: 3 array tasks and the merge ran on Slurm $(sinfo -V | cut -d' ' -f2), table merged ($d/sweep/table.json)"

# The time limit: one run of several limits' length. Slurm sends TERM `lead` s ahead of the
# limit (or up to a minute earlier), hopper checkpoints and exits 130, the task requeues itself
# and resumes; meanwhile the same run goes uninterrupted outside Slurm, for the bits.
limit=${SLURM_LOCAL_LIMIT:-1}
if [ "$limit" != 0 ]; then
  sed -e 's/= \[12, 14, 16\]/= [12]/' -e "s/^\"run.duration_s\" = .*/\"run.duration_s\" = ${SLURM_LOCAL_RUN_S:-3}/" \
    "$d/tiny.toml" > "$d/limit.toml"
  "$hopper" sweep "$d/limit.toml" --out "$d/limit" --emit slurm --slurm-time="$limit" \
    --slurm-signal-lead="${SLURM_LOCAL_LEAD_S:-20}" > /dev/null || fail "hopper sweep --emit slurm (time limit)"
  t0=$(date +%s)
  (cd /; bash "$d/limit/submit.sh") || fail "submit.sh (time limit)" "$d/slurmctld.log"
  "$hopper" sweep "$d/limit.toml" --out "$d/limit_ref" --quiet > "$d/limit_ref.log" 2>&1 &
  ref=$!
  wait_queue "${SLURM_LOCAL_LIMIT_TIMEOUT:-1200}"
  wait "$ref" || fail "the uninterrupted run ($d/limit_ref.log)" "$d/limit_ref.log"
  run=$d/limit/outlet_mm-12
  n=$(cat "$d"/limit/requeues/* 2> /dev/null || echo 0)
  echo "slurm_local: time limit $limit min: $n requeue(s) in $(($(date +%s) - t0)) s; the run's log:"
  sed 's/^/    /' "$run/log.txt"
  [ -s "$run/results.json" ] || fail "no $run/results.json" "$d"/limit/slurm-runs-*.out "$run/log.txt"
  [ "$n" -ge 1 ] || fail "never stopped at its time limit: make the run longer (SLURM_LOCAL_RUN_S)" "$d"/limit/slurm-runs-*.out
  python3 "$root/tests/sweep/same_results.py" "$d/limit_ref/outlet_mm-12/results.json" "$run/results.json" ||
    fail "requeued run differs from the uninterrupted one"
  echo "slurm_local: the run requeued $n time(s) at its time limit equals the uninterrupted run, bit for bit"
fi
echo "slurm_local: PASS"
