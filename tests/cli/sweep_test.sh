#!/usr/bin/env bash
# cli.sweep: `tava sweep` gives the same bytes in one run, on other thread counts, in shares merged, after a
# cell limit and after a signal (both resumed); a folder of another sweep and an incomplete merge are refused.
#
#   tests/cli/sweep_test.sh TAVA_BINARY
set -euo pipefail
TAVA=$(realpath "$1")
W=$(mktemp -d /tmp/tava-sweep.XXXXXX)
pid=
cleanup() {
  local rc=$?
  [ -n "$pid" ] && kill "$pid" 2>/dev/null || true
  rm -rf "$W"
  exit "$rc"
}
trap cleanup EXIT
fail() { echo "sweep_test: FAIL: $*" >&2; exit 1; }
same() { diff -r "$1" "$2" >/dev/null || { diff -r "$1" "$2" | head -5 >&2; fail "$2 differs from $1"; }; }

AXES=(--vary population.kappa=0.1,1 --vary model.gamma=0.8:0.9:3 --participants 3,4 --replications 2)
GRID=("${AXES[@]}" --seed 5)
"$TAVA" sweep "${GRID[@]}" --threads 2 --out "$W/one" >"$W/one.txt"
grep -q "12 cells x 2 replications" "$W/one.txt" || fail "summary line: $(cat "$W/one.txt")"
[ "$(ls "$W/one/cells" | wc -l)" -eq 12 ] || fail "not 12 cell files"
head -1 "$W/one/sweep.csv" | grep -qx \
  "cell,population.kappa,model.gamma,participants,replications,measure,strategy,n,mean,sd,p_median,power" ||
  fail "sweep.csv header: $(head -1 "$W/one/sweep.csv")"
# 12 cells x the simulated measures x 3 strategies of exp2
measures=$(grep -c '^1,0.1,0.8,3,2,.*,non-learner,' "$W/one/sweep.csv")
[ "$(($(wc -l <"$W/one/sweep.csv") - 1))" -eq $((12 * measures * 3)) ] || fail "sweep.csv rows"
grep -q '^12,1,0.9,4,2,[a-z_]*,adaptive-learner,8,' "$W/one/sweep.csv" || fail "the last cell's row (n = 4 x 2)"
[ "$(grep -c '<table>' "$W/one/sweep.html")" -eq "$measures" ] || fail "one heatmap per measure in sweep.html"
grep -q '"path": "sweep.csv"' "$W/one/datapackage.json" || fail "datapackage.json lists sweep.csv"

# the thread count changes nothing
"$TAVA" sweep "${GRID[@]}" --threads 1 --out "$W/t1" >/dev/null
same "$W/one" "$W/t1"

# shares on "other machines", merged
for i in 1 2 3; do "$TAVA" sweep "${GRID[@]}" --task "$i/3" --out "$W/task-$i" >/dev/null; done
[ ! -e "$W/task-1/sweep.csv" ] || fail "a share wrote sweep.csv"
if "$TAVA" sweep --merge "$W/task-1" "$W/task-3" --out "$W/partial" 2>"$W/err.txt"; then fail "merge without share 2"; fi
grep -q "cell 5 of 12 is in none of the folders" "$W/err.txt" || fail "missing-share message: $(cat "$W/err.txt")"
"$TAVA" sweep --merge "$W/task-1" "$W/task-2" "$W/task-3" --out "$W/merged" >/dev/null
same "$W/one" "$W/merged"

# a cell limit, then the same command again: the finished cells are kept, the bytes the same
"$TAVA" sweep "${GRID[@]}" --max-cells 5 --out "$W/resumed" >"$W/limit.txt"
grep -q "5 of 12 cells are done; run the same command again" "$W/limit.txt" || fail "limit: $(cat "$W/limit.txt")"
[ "$(ls "$W/resumed/cells" | wc -l)" -eq 5 ] && [ ! -e "$W/resumed/sweep.csv" ] || fail "after --max-cells 5"
touch -d '2000-01-01' "$W/resumed/cells/cell-000001.json"
"$TAVA" sweep "${GRID[@]}" --out "$W/resumed" >/dev/null
[ "$(stat -c %Y "$W/resumed/cells/cell-000001.json")" -eq "$(date -d 2000-01-01 +%s)" ] ||
  fail "a finished cell was run again"
same "$W/one" "$W/resumed"

# a signal midway (SIGTERM, as Slurm sends at a time limit): exit 1, finished cells kept, resumed to the same bytes
BIG=(--vary population.kappa=0.1,0.4,0.7,1 --participants 6,8 --replications 8 --seed 5)
"$TAVA" sweep "${BIG[@]}" --threads 2 --out "$W/big" >/dev/null
"$TAVA" sweep "${BIG[@]}" --threads 1 --out "$W/killed" >/dev/null 2>"$W/kill.txt" &
pid=$!
for _ in $(seq 1 600); do
  [ "$(ls "$W/killed/cells" 2>/dev/null | wc -l)" -ge 1 ] && break
  sleep 0.05
done
kill -TERM "$pid"
rc=0
wait "$pid" || rc=$?
pid=
done_cells=$(ls "$W/killed/cells" | wc -l)
if [ "$rc" -ne 0 ]; then
  [ "$rc" -eq 1 ] || fail "interrupted sweep: exit $rc (expected 1)"
  grep -q "interrupted; $done_cells of 8 cells are done" "$W/kill.txt" || fail "interrupt message: $(cat "$W/kill.txt")"
  [ ! -e "$W/killed/sweep.csv" ] || fail "an interrupted sweep wrote sweep.csv"
else
  echo "sweep_test: note: the sweep finished before the signal arrived"
fi
"$TAVA" sweep "${BIG[@]}" --out "$W/killed" >/dev/null
same "$W/big" "$W/killed"

# a folder of another sweep is refused, naming the file that differs
if "$TAVA" sweep "${AXES[@]}" --seed 6 --out "$W/one" 2>"$W/err.txt"; then fail "another seed in the same folder"; fi
grep -q -- "--out: .*/one holds another sweep (its sweep.json differs" "$W/err.txt" || fail "$(cat "$W/err.txt")"
# shares of two sweeps are not merged
"$TAVA" sweep "${AXES[@]}" --seed 6 --task 2/3 --out "$W/other-2" >/dev/null
if "$TAVA" sweep --merge "$W/task-1" "$W/other-2" "$W/task-3" --out "$W/mixed" 2>"$W/err.txt"; then
  fail "merged shares of two sweeps"
fi
grep -q "other-2 belongs to another sweep" "$W/err.txt" || fail "$(cat "$W/err.txt")"
echo "sweep_test: ok"
