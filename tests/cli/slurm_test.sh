#!/usr/bin/env bash
# slurm.sweep: `tava sweep --slurm` on a real single-node Slurm of its own (munged, slurmctld and slurmd started
# here as root with a generated slurm.conf in a temporary folder, every daemon stopped on exit): the job array's
# shares and the dependent merge give the bytes of a local run. Exit 77 (ctest: skipped) with the reason where
# Slurm cannot start (not root, slurm-wlm or munge missing, the daemons do not come up).
#
#   tests/cli/slurm_test.sh TAVA_BINARY
#   TAVA_SLURM_GRID="--vary … --replications 50" tests/cli/slurm_test.sh TAVA_BINARY   (scripts/sweep-bench.sh:
#   another grid; the local and the Slurm run's wall times are printed)
set -euo pipefail
TAVA=$(realpath "$1")
skip() { echo "slurm_test: SKIPPED: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "needs root (slurmd runs the jobs as root here)"
for p in munged slurmctld slurmd sbatch squeue sinfo; do
  command -v "$p" >/dev/null || skip "$p not found (scripts/install-deps.sh test installs slurm-wlm and munge)"
done
W=$(mktemp -d /tmp/tava-slurm.XXXXXX)
chmod 700 "$W"
pids=()
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  done
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then
    echo "slurm_test: FAILED; logs:" >&2
    tail -n 15 "$W"/*.log "$W"/out/slurm/*.out >&2 2>/dev/null || true
  fi
  rm -rf "$W"
  exit "$rc"
}
trap cleanup EXIT
fail() { echo "slurm_test: FAIL: $*" >&2; exit 1; }

# munge: a key of this run, its own socket
mkdir -m 700 "$W/munge"
dd if=/dev/urandom of="$W/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$W/munge/munge.key"
munged --foreground --force --key-file="$W/munge/munge.key" --socket="$W/munge/socket" \
  --pid-file="$W/munge/munged.pid" --log-file="$W/munged.log" --seed-file="$W/munge/seed" >>"$W/munged.log" 2>&1 &
pids+=($!)
for _ in $(seq 1 50); do [ -S "$W/munge/socket" ] && break; sleep 0.1; done
[ -S "$W/munge/socket" ] || skip "munged did not start: $(tail -n 3 "$W/munged.log" 2>/dev/null)"

host=$(hostname -s)
port=$((20000 + RANDOM % 20000))
mkdir -p "$W/state" "$W/spool"
cat >"$W/slurm.conf" <<EOF
ClusterName=tavatest
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$W/munge/socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool
SlurmctldPidFile=$W/slurmctld.pid
SlurmdPidFile=$W/slurmd.pid
SlurmctldLogFile=$W/slurmctld.log
SlurmdLogFile=$W/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
ReturnToService=2
MpiDefault=none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SwitchType=switch/none
NodeName=$host CPUs=2 RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$W/slurm.conf"
slurmctld -D -i -f "$SLURM_CONF" >>"$W/slurmctld.log" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >>"$W/slurmd.log" 2>&1 &
pids+=($!)
state=
for _ in $(seq 1 100); do
  state=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || skip "the node did not become idle (state '$state'): $(tail -n 3 "$W/slurmctld.log" "$W/slurmd.log")"

GRID=(--vary population.kappa=0.1,1 --vary model.gamma=0.8:0.9:3 --participants 3,4 --replications 2 --seed 5)
[ -n "${TAVA_SLURM_GRID:-}" ] && read -r -a GRID <<<"$TAVA_SLURM_GRID"
t0=$(date +%s.%N)
"$TAVA" sweep "${GRID[@]}" --threads 2 --out "$W/local" >/dev/null
t1=$(date +%s.%N)
"$TAVA" sweep "${GRID[@]}" --out "$W/out" --slurm 4 --json >"$W/submit.json"
grep -Eq '"array_job":"[0-9]+","merge_job":"[0-9]+"' "$W/submit.json" || fail "submission: $(cat "$W/submit.json")"
merge=$(sed -E 's/.*"merge_job":"([0-9]+)".*/\1/' "$W/submit.json")
array=$(sed -E 's/.*"array_job":"([0-9]+)".*/\1/' "$W/submit.json")
job=$(scontrol show job "$merge" 2>/dev/null || true)
if echo "$job" | grep -q "JobState=PENDING"; then  # still waiting: its dependency is the array
  echo "$job" | grep -q "Dependency=afterok:${array}_\*" || fail "the merge job does not wait for the array: $job"
fi
for _ in $(seq 1 "${TAVA_SLURM_POLLS:-450}"); do
  [ -z "$(squeue -h -j "$merge" 2>/dev/null)" ] && [ -e "$W/out/sweep.csv" ] && break
  sleep 0.1
done
[ -e "$W/out/sweep.csv" ] || fail "no sweep.csv from the merge job $merge: $(squeue 2>&1 | head -5)"
t2=$(date +%s.%N)
[ -n "${TAVA_SLURM_GRID:-}" ] && echo "slurm_test: wall time local (2 threads) $(echo "$t1 - $t0" | bc) s, Slurm (4 array tasks of 1 CPU on 2 CPUs + merge, from submission) $(echo "$t2 - $t1" | bc) s"
[ "$(ls -d "$W"/out/task-* | wc -l)" -eq 4 ] || fail "not 4 shares"
grep -q '^#SBATCH --array=1-4$' "$W/out/sweep.sbatch" || fail "sweep.sbatch: no --array=1-4"
diff -r -x 'task-*' -x slurm -x '*.sbatch' "$W/local" "$W/out" || fail "the Slurm run differs from the local run"
echo "slurm_test: ok (job array of 4 shares and the merge job $merge: the local run's bytes)"
