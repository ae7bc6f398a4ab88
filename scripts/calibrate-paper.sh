#!/usr/bin/env bash
# The README's calibration ("A participant model calibrated on one experiment, predicting the other"):
# every participant-model family fitted on Experiment 1 and checked against Experiment 2, and fitted on
# Experiment 2 and checked against Experiment 1; the chosen family's forward fit in OUT (validation.csv,
# fit.html with its profiles), its reverse fit in OUT/reverse, every family under OUT/families/, the power of
# the forward prediction's performance ANOVA with 24 participants in OUT/power, and the README's tables in
# OUT/summary.md. Usage: scripts/calibrate-paper.sh OUT   (TAVA=path/to/tava, THREADS=2 by default;
# SIZE=smoke: the same steps with a few participants and evaluations, for the test of this script)
set -euo pipefail
out=${1:?usage: scripts/calibrate-paper.sh OUT}
here=$(cd "$(dirname "$0")/.." && pwd)
tava=${TAVA:-$here/build/apps/tava/tava}
threads=${THREADS:-2}
exp1=$here/data/table1_exp1.csv
exp2=$here/data/table1_exp2.csv
mkdir -p "$out/families"

# The families (docs/population.md §1, §1.1), each with its own parameters and, for disuse and own-judgement,
# the after-scan Beta the paper leaves open. The number of threats stays the authors' code's (23 of 40,
# layout.threat_fraction = 0.575): the paper does not state it, and fitted it trades against the scan noise
# along a ridge that twelve means cannot resolve (README, "What holds and what does not").
declare -A model fit
model[disuse]=disuse
fit[disuse]=population.kappa,layout.scan_a,layout.scan_b
model[own-judgement]=own-judgement
fit[own-judgement]=population.follow_rate,population.kappa,layout.scan_a,layout.scan_b
model[three-weights]=disuse
fit[three-weights]=population.choice_weight_shift,population.judge_weight_shift,population.discount_slope,population.scan_noise_sd,population.kappa
model[discounting]=disuse
fit[discounting]=population.choice_weight_shift,population.discount_slope,population.scan_noise_sd,population.kappa
families=(disuse own-judgement three-weights discounting)
# Chosen by argument and by the fitting experiment (README): the judging weight stays the stated one, because
# Experiment 1's robot (weight 0.8, the population's mean) gives almost no recommendation that the two would
# judge differently, so Experiment 1 cannot identify it. Never by the predicted experiment's rows.
chosen=discounting
case ${SIZE:-full} in
  full) common=(--participants 200 --early-participants 60 --max-evaluations 150 --starts 4) profile=5 replications=200 ;;
  smoke) common=(--participants 12 --early-participants 6 --max-evaluations 4 --starts 1) profile=3 replications=4 ;;
  *) echo "SIZE must be full or smoke, not '$SIZE'" >&2 && exit 2 ;;
esac
common+=(--seed 1 --threads "$threads")

calibrate() {  # family direction dir
  local family=$1 direction=$2 dir=$3 study target validate design extra=(--no-se)
  if [ "$direction" = forward ]; then
    study=exp1 target=$exp1 validate=$exp2 design=exp2
  else
    study=exp2 target=$exp2 validate=$exp1 design=exp1
  fi
  [ "$family" = "$chosen" ] && extra=(--profile "$profile")  # curvature SEs and the profiles for the chosen family
  local load
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  /usr/bin/time -f "%e %U %S" -o "$dir.time" "$tava" calibrate --study "$study" --model "${model[$family]}" \
    --target "$target" --fit "${fit[$family]}" "${common[@]}" "${extra[@]}" --validate "$validate" \
    --study-validate "$design" --out "$dir" --json >"$dir.json"
  read -r wall user sys <"$dir.time"
  echo "$family $direction: ${wall} s wall, ${user} s user + ${sys} s sys CPU (load before: $load)" |
    tee -a "$out/times.txt"
}

: >"$out/times.txt"
for family in "${families[@]}"; do
  for direction in forward reverse; do
    calibrate "$family" "$direction" "$out/families/$family-$direction"
  done
done
rm -rf "$out/reverse"
cp -r "$out/families/$chosen-forward/." "$out/"
cp -r "$out/families/$chosen-reverse" "$out/reverse"
cp "$out/families/$chosen-forward.json" "$out/calibrate.json"
cp "$out/families/$chosen-reverse.json" "$out/reverse/calibrate.json"

# The paper's "no significant performance difference" in Experiment 2: how often a simulated 24-participant
# replication of the forward prediction finds none (RM-ANOVA at .05, the paper's test; tava power).
"$tava" power --study "$out/validation_study.toml" --participants 24 --replications "$replications" --seed 1 \
  --threads "$threads" --out "$out/power" --json >"$out/power.json"

python3 "$here/scripts/calibrate-summary.py" "$out" "$chosen" "${families[@]}" >"$out/summary.md"
cat "$out/summary.md"
