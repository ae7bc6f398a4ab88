#!/bin/sh
# `tava report` end to end on data/report (two studies, one simulated, one human): exit code, files written,
# Table 1 contents in three formats, SVG charts embedded in an offline HTML page; and exit code 2 on bad input.
# Usage: report_cli_test.sh TAVA DATA_DIR OUT_DIR
set -u
tava=$1 data=$2 out=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out"
"$tava" report --data "$data" --out "$out" > "$out.log" 2>&1; rc=$?
[ $rc -eq 0 ] || { cat "$out.log"; fail "tava report exited with $rc"; }
for f in report.html report.md table1.md table1.tex table1.csv results.json \
         figures/exp-sim_average_trust.svg figures/exp-sim_trust_over_sites.svg \
         figures/exp__human___pilot_muir_trust.svg; do
  [ -s "$out/$f" ] || fail "missing $f"
done
[ ! -e "$out/figures/exp-sim_muir_trust.svg" ] || fail "muir_trust is empty for the simulated study but was charted"
grep -q "Muir trust (0–100): skipped, column 'muir_trust' is empty for every participant" "$out/table1.md" || fail "no skip note"
grep -q '^| Muir trust (0–100)\*\* | 53.27 ± 4.70 | 68.43 ± 7.86 | 73.67 ± 11.26 | F(2, 10) = 9.79 | .004 | .66 | \[.25, .81\] |$' "$out/table1.md" \
  || fail "Table 1 Muir row (Markdown)"
grep -q 'Workload (NASA-TLX, 0–100): 1 participant(s) without a value for every strategy excluded' "$out/table1.md" \
  || fail "listwise note"
grep -q 'Average trust$^{\*\*\*}$ & 0.50 $\\pm$ 0.05' "$out/table1.tex" || fail "Table 1 (LaTeX)"
grep -q '^"exp ""human"", pilot",muir_trust,' "$out/table1.csv" || fail "Table 1 (CSV, quoted study name)"
grep -q 'Average trust</b>: F(2, 14) = 29.51, p &lt; .001' "$out/report.html" || fail "results text in HTML"
[ "$(grep -c '<svg ' "$out/report.html")" -eq 13 ] || fail "expected 13 inline SVG charts in report.html"
! grep -q -i -E '<script|<link|src="http|href="http' "$out/report.html" || fail "report.html is not self-contained"
! grep -q -E 'nan|NaN' "$out"/figures/*.svg || fail "NaN in a chart"
grep -q '"correction": "none"' "$out/results.json" || fail "results.json"
# Bad input: exit code 2 with a message naming the problem.
mkdir -p "$out/empty"
"$tava" report --data "$out/empty" > "$out.err" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "missing missions.csv: exit $rc, expected 2"
grep -q "no missions.csv" "$out.err" || fail "missing missions.csv message"
echo "report_cli_test: ok"
