#!/usr/bin/env bash
# cli.power.golden: `tava power` runs as the sweep over N (libs/sim sweep.hpp) and still writes the bytes it wrote
# before (golden/power/: written by the last `tava power` before the sweep existed, with these options).
#
#   tests/cli/power_golden_test.sh TAVA_BINARY
set -euo pipefail
TAVA=$(realpath "$1")
GOLDEN=$(cd "$(dirname "$0")/golden/power" && pwd)
W=$(mktemp -d /tmp/tava-power-golden.XXXXXX)
trap 'rm -rf "$W"' EXIT
for threads in 1 2; do
  "$TAVA" power --participants 4,6 --replications 6 --seed 7 --threads "$threads" --out "$W/$threads" >/dev/null
  for f in power.csv replications.csv; do
    cmp "$GOLDEN/$f" "$W/$threads/$f" || { echo "power_golden_test: FAIL: $f (--threads $threads)" >&2; exit 1; }
  done
done
echo "power_golden_test: ok"
