#!/usr/bin/env bash
# The figures of bench/README.md "tava sweep": the issue's sweep (2 keys x 3 values x 2 sample sizes x 50
# replications) locally, in 3 shares merged and through Slurm (tests/cli/slurm_test.sh with that grid), the bytes
# compared; then the time at growing participants x replications x cells. Prints `uptime` with each figure.
#
#   scripts/sweep-bench.sh [TAVA_BINARY]     (default build/apps/tava/tava)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
TAVA=$(realpath "${1:-$ROOT/build/apps/tava/tava}")
W=$(mktemp -d /tmp/tava-sweep-bench.XXXXXX)
trap 'rm -rf "$W"' EXIT
GRID="--vary population.kappa=0.1,0.5,1 --vary model.gamma=0.8:0.9:3 --participants 12,24 --replications 50 --seed 1"
timed() {  # wall and user+system CPU seconds of a command
  local t0 t1 c0 c1
  t0=$(date +%s.%N)
  /usr/bin/time -f "%U %S" -o "$W/cpu" "$@" >/dev/null
  t1=$(date +%s.%N)
  printf "wall %.1f s, cpu %.1f s" "$(echo "$t1 - $t0" | bc)" "$(awk '{print $1 + $2}' "$W/cpu")"
}
echo "== the issue's sweep: 18 cells x 50 replications ($(uptime))"
# shellcheck disable=SC2086
echo "local, 2 threads: $(timed "$TAVA" sweep $GRID --threads 2 --out "$W/one")"
for i in 1 2 3; do
  # shellcheck disable=SC2086
  echo "share $i/3, 1 thread: $(timed "$TAVA" sweep $GRID --threads 1 --task $i/3 --out "$W/share-$i")"
done
"$TAVA" sweep --merge "$W"/share-{1,2,3} --out "$W/merged" >/dev/null
diff -r "$W/one" "$W/merged" && echo "3 shares merged: identical to the local run"
TAVA_SLURM_GRID="$GRID" TAVA_SLURM_POLLS=6000 "$ROOT/tests/cli/slurm_test.sh" "$TAVA"
echo "== growth: cells x participants x replications, 1 thread ($(uptime))"
for size in "2 12 10" "4 12 10" "4 24 10" "4 24 20"; do
  read -r k n r <<<"$size"
  values=$(seq -s, 1 "$k" | sed 's/\([0-9]\)/0.\1/g')
  echo "cells $k, participants $n, replications $r ($((k * n * r)) simulated participants):" \
    "$(timed "$TAVA" sweep --vary population.kappa="$values" --participants "$n" --replications "$r" --threads 1 \
      --out "$W/grow-$k-$n-$r")"
done
echo "($(uptime))"
