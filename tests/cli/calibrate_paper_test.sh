#!/usr/bin/env bash
# scripts/calibrate-paper.sh at SIZE=smoke: every step of the README's calibration runs and leaves the files
# the README names; the chosen forward fit fits exactly the parameters of the README's command; a bad SIZE is
# exit 2. Usage: calibrate_paper_test.sh TAVA SOURCE_DIR
set -euo pipefail
tava=$1 src=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

TAVA=$tava SIZE=smoke THREADS=2 bash "$src/scripts/calibrate-paper.sh" "$out/cal" >"$out/log" 2>&1 ||
  { cat "$out/log"; fail "the script failed"; }
for f in summary.md times.txt fit.html validation.csv validation_study.toml calibrate.json reverse/validation.csv \
  reverse/calibrate.json power/power.csv; do
  [ -s "$out/cal/$f" ] || fail "$f is missing or empty"
done
for family in disuse own-judgement three-weights discounting; do
  for direction in forward reverse; do
    [ -s "$out/cal/families/$family-$direction.json" ] || fail "families/$family-$direction.json is missing"
  done
  grep -q "^| $family" "$out/cal/summary.md" || fail "summary.md has no row for $family"
done
grep -q '^| discounting (chosen) |' "$out/cal/summary.md" || fail "summary.md does not mark the chosen family"
[ "$(wc -l <"$out/cal/times.txt")" -eq 8 ] || fail "times.txt should have the 8 fits"

# the README's command and the script's chosen forward fit name the same parameters, in the same order
readme=$(sed -n '/^tava calibrate --study exp1 --model disuse/,/--out out\/calibration/p' "$src/README.md" |
  grep -o -- '--fit [^ ]*' | cut -d' ' -f2)
[ -n "$readme" ] || fail "the README's calibrate command was not found"
fitted=$(python3 -c 'import json,sys; print(",".join(p["name"] for p in json.load(open(sys.argv[1]))["parameters"]))' \
  "$out/cal/calibrate.json")
[ "$readme" = "$fitted" ] || fail "README fits '$readme', the script '$fitted'"

rc=0
SIZE=huge TAVA=$tava bash "$src/scripts/calibrate-paper.sh" "$out/bad" 2>"$out/err" || rc=$?
[ "$rc" -eq 2 ] || fail "SIZE=huge gave exit $rc, not 2"
grep -q "SIZE must be full or smoke, not 'huge'" "$out/err" || fail "SIZE=huge: $(cat "$out/err")"
echo "calibrate-paper.sh smoke run: ok"
