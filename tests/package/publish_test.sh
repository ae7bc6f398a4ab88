#!/usr/bin/env bash
# package.publish: the README's "Publish" workflow, every command run. datapackage.json beside the outputs of
# `tava simulate`, `tava merge`, `tava power`, `tava sweep`, `tava calibrate` and in the study package of a
# database (GET /api/admin/export/package.zip and `tava export`), each validated by the npm `datapackage` library
# (validate.mjs: descriptor, header = schema fields, every row cast by its Table Schema); the package's CSVs are
# the server's exports byte for byte, and `tava report` reads the package folder. On SQLite, and on PostgreSQL
# (a database of its own) when TAVA_TEST_POSTGRES_URL is set.
#
#   tests/package/publish_test.sh TAVA_BINARY NODE
set -euo pipefail
TAVA=$(realpath "$1")
NODE=${2:-node}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
VALIDATE="$ROOT/tests/package/validate.mjs"
W=$(mktemp -d /tmp/tava-publish.XXXXXX)
pid=
pg_db=
cleanup() {
  local rc=$?
  [ -n "$pid" ] && kill "$pid" 2>/dev/null || true
  [ -n "$pg_db" ] && psql "$TAVA_TEST_POSTGRES_URL" -qc "DROP DATABASE IF EXISTS $pg_db WITH (FORCE)" >/dev/null 2>&1 || true
  if [ "$rc" -ne 0 ]; then
    echo "publish_test: FAILED; logs:" >&2
    tail -n 20 "$W"/*.txt >&2 2>/dev/null || true
  fi
  rm -rf "$W"
  exit "$rc"
}
trap cleanup EXIT
fail() { echo "publish_test: FAIL: $*" >&2; exit 1; }
validate() { (cd "$ROOT" && "$NODE" "$VALIDATE" "$@") || fail "not a valid data package: $*"; }

# simulate, a task of its own (three objectives), shards merged, power
"$TAVA" simulate --participants 4 --seed 3 --out "$W/sim" >/dev/null
"$TAVA" simulate --study "$ROOT/examples/studies/drone-battery.toml" --participants 3 --out "$W/drone" >/dev/null
"$TAVA" simulate --participants 4 --seed 3 --shard 1/2 --out "$W/s1" >/dev/null
"$TAVA" simulate --participants 4 --seed 3 --shard 2/2 --out "$W/s2" >/dev/null
"$TAVA" merge "$W/s1" "$W/s2" --out "$W/merged" >/dev/null
cmp "$W/sim/datapackage.json" "$W/merged/datapackage.json" || fail "merge's datapackage.json is not the unsharded run's"
"$TAVA" power --participants 6 --replications 2 --out "$W/power" >/dev/null
"$TAVA" sweep --vary population.kappa=0.5,1 --participants 3 --replications 2 --out "$W/sweep" >/dev/null
"$TAVA" calibrate --target "$ROOT/data/table1_exp1.csv" --fit population.kappa --participants 4 --max-evaluations 3 \
  --validate "$ROOT/data/table1_exp2.csv" --out "$W/calibrate" >/dev/null
validate "$W/sim" "$W/drone" "$W/merged" "$W/power" "$W/sweep" "$W/calibrate"

# A database with participants: tava serve, three simulated participants through the API.
cat >"$W/study.toml" <<'STUDY'
base = "exp2"
name = "publish-test"

[testbed]
deploy_wait_s = 0
search_wait_s = 0

[preregistration]
participants = 3
alpha = 0.05
stopping_rule = "stop at 3 complete participants"
exclusions = ["flag_hidden"]

[[preregistration.hypothesis]]
id = "H1"
measure = "agreements"

[[preregistration.hypothesis]]
id = "H2"
measure = "average_trust"
contrast = "adaptive-learner vs non-learner"
direction = "greater"
STUDY
"$TAVA" preregister --study "$W/study.toml" --out "$W/plan" --replications 2 >/dev/null
grep -q '"study_sha256": "[0-9a-f]\{64\}"' "$W/plan/plan.json" || fail "plan.json has no study_sha256"
grep -q '^| H2 | `average_trust` | adaptive-learner vs non-learner | greater | paired t-test' "$W/plan/plan.md" ||
  fail "plan.md: no H2 row"
port=19280
while (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; do port=$((port + 1)); done
run_store() {  # run_store DB LABEL
  local db=$1 label=$2 out="$W/$2"
  mkdir -p "$out"
  "$TAVA" serve --study "$W/study.toml" --db "$db" --port "$port" --web "$ROOT/web" --admin-token-file "$out/token" \
    >"$W/serve-$label.txt" 2>&1 &
  pid=$!
  for _ in $(seq 1 100); do curl -s -o /dev/null "http://127.0.0.1:$port/api/health" && break; sleep 0.1; done
  local token
  token=$(cat "$out/token")
  "$TAVA" loadtest --url "http://127.0.0.1:$port" --participants 3 --study "$W/study.toml" --seed 5 \
    --admin-token "$token" >"$W/loadtest-$label.txt" 2>&1 || fail "loadtest ($label)"
  curl -sf -H "Authorization: Bearer $token" -o "$out/package.zip" "http://127.0.0.1:$port/api/admin/export/package.zip?include=loadtest" ||
    fail "GET package.zip ($label)"
  local code
  code=$(curl -s -o /dev/null -w '%{http_code}' "http://127.0.0.1:$port/api/admin/export/package.zip")
  [ "$code" = 401 ] || fail "package.zip without the admin token: HTTP $code ($label)"
  code=$(curl -s -o /dev/null -w '%{http_code}' -H "Authorization: Bearer $token" \
    "http://127.0.0.1:$port/api/admin/export/package.zip?excluded=maybe")
  [ "$code" = 400 ] || fail "package.zip?excluded=maybe: HTTP $code ($label)"
  for f in missions.csv trials.csv questionnaires.csv participants.csv events.csv; do
    curl -sf -H "Authorization: Bearer $token" -o "$out/$f" "http://127.0.0.1:$port/api/admin/export/$f?include=loadtest" || fail "GET $f"
  done
  # The admin report of a study with a [preregistration]: its plan checked, as tava report --plan does.
  curl -sf -H "Authorization: Bearer $token" -o "$out/admin-report.html" "http://127.0.0.1:$port/api/admin/report?include=loadtest" ||
    fail "GET /api/admin/report ($label)"
  grep -q '<section id="preregistration"><pre>## Preregistration' "$out/admin-report.html" ||
    fail "the admin report has no Preregistration section ($label)"
  grep -Eq '^\| H1 \| `agreements` \| omnibus \| two-sided \| F\(2, 4\) = .* \| (not )?supported \|$' "$out/admin-report.html" ||
    fail "the admin report has no H1 verdict ($label)"
  grep -q '^| H2 | `average_trust` | adaptive-learner vs non-learner | greater | mean difference' "$out/admin-report.html" ||
    fail "the admin report has no H2 result ($label)"
  if grep -q 'another study definition\|another N' "$out/admin-report.html"; then
    fail "the admin report flags a deviation of its own study ($label)"
  fi
  kill "$pid"
  wait "$pid" 2>/dev/null || true
  pid=
  # tava export opens the database read-only: a read-only file exports, and its bytes do not change.
  local before=
  if [ "$label" = sqlite ]; then
    chmod 444 "$db"
    before=$(sha256sum "$db")
  fi
  "$TAVA" export --db "$db" --study publish-test --include loadtest --out "$out/export" >/dev/null || fail "tava export ($label)"
  if [ "$label" = sqlite ]; then
    [ "$(sha256sum "$db")" = "$before" ] || fail "tava export changed the database"
    [ ! -s "$db-wal" ] || fail "tava export wrote to the database's WAL"
    chmod 644 "$db"
  fi
  validate "$out/package.zip" "$out/export"
  for f in missions.csv trials.csv questionnaires.csv participants.csv events.csv study.toml datapackage.json \
    dataset_description.json run.json README.md; do
    [ -s "$out/export/$f" ] || fail "tava export wrote no $f ($label)"
  done
  for f in missions.csv trials.csv questionnaires.csv participants.csv events.csv; do
    cmp "$out/$f" "$out/export/$f" || fail "$f of tava export is not the server's export ($label)"
  done
  [ "$(grep -c . "$out/export/participants.csv")" = 4 ] || fail "participants.csv: not 3 participants ($label)"
  "$NODE" -e '
    const fs = require("fs"); const d = process.argv[1];
    const run = JSON.parse(fs.readFileSync(d + "/run.json")), ds = JSON.parse(fs.readFileSync(d + "/dataset_description.json"));
    const crypto = require("crypto");
    const sha = crypto.createHash("sha256").update(fs.readFileSync(d + "/study.toml")).digest("hex");
    if (run.study_versions.length !== 1 || run.study_versions[0].sha256 !== sha) throw new Error("run.json study_versions");
    if (!/^tava /.test(run.tool) || !run.commit || !/Z$/.test(run.exported_at)) throw new Error("run.json: " + JSON.stringify(run));
    if (ds["@type"] !== "Dataset" || !ds.name || !ds.description || ds.variableMeasured.length < 50) throw new Error("dataset_description.json");
  ' "$out/export" || fail "run.json / dataset_description.json ($label)"
  "$TAVA" report --data "$out/export" --out "$out/report" >/dev/null || fail "tava report of the package ($label)"
}

run_store "$W/tava.db" sqlite
if [ -n "${TAVA_TEST_POSTGRES_URL:-}" ]; then
  pg_db=tava_publish_$$
  psql "$TAVA_TEST_POSTGRES_URL" -qc "CREATE DATABASE $pg_db" >/dev/null
  run_store "${TAVA_TEST_POSTGRES_URL%/*}/$pg_db" postgres
fi

# tava report --plan: the package of the plan's study, N and exclusions has no deviation; verdicts for both
# hypotheses.
"$TAVA" report --data "$W/sqlite/export" --out "$W/r1" --plan "$W/plan/plan.json" >"$W/r1.txt"
grep -q "No deviations from the plan" "$W/r1/preregistration.md" || fail "deviations flagged: $(cat "$W/r1/preregistration.md")"
grep -Eq '^\| H1 \| `agreements` \| omnibus \| two-sided \| F\(2, 4\) = .* \| (not )?supported \|$' "$W/r1/preregistration.md" ||
  fail "no H1 verdict: $(cat "$W/r1/preregistration.md")"
grep -q '## Preregistration' "$W/r1/report.md" && grep -q 'id="preregistration"' "$W/r1/report.html" ||
  fail "the report has no Preregistration section"
# A plan of another definition (N = 4): both flagged.
sed 's/^participants = 3$/participants = 4/' "$W/study.toml" >"$W/study4.toml"
"$TAVA" preregister --study "$W/study4.toml" --out "$W/plan4" --replications 1 >/dev/null
"$TAVA" report --data "$W/sqlite/export" --out "$W/r2" --plan "$W/plan4/plan.json" >"$W/r2.txt"
grep -q "deviation from the plan: another study definition" "$W/r2.txt" || fail "another study hash not flagged"
grep -q "deviation from the plan: another N: 3 participants analysed, 4 planned" "$W/r2.txt" || fail "another N not flagged"
# p00001 excluded on the admin page (no flag of the rules): flagged, and N = 2.
"$TAVA" serve --study "$W/study.toml" --db "$W/tava.db" --port "$port" --web "$ROOT/web" --admin-token-file "$W/sqlite/token" \
  >"$W/serve-again.txt" 2>&1 &
pid=$!
for _ in $(seq 1 100); do curl -s -o /dev/null "http://127.0.0.1:$port/api/health" && break; sleep 0.1; done
curl -sf -X POST -H "Authorization: Bearer $(cat "$W/sqlite/token")" -H 'Content-Type: application/json' \
  -d '{"excluded": true}' "http://127.0.0.1:$port/api/admin/participants/p00001/exclude" >/dev/null || fail "exclude"
kill "$pid"
wait "$pid" 2>/dev/null || true
pid=
"$TAVA" export --db "$W/tava.db" --study publish-test --include loadtest --out "$W/excluded" >/dev/null
"$TAVA" report --data "$W/excluded" --out "$W/r3" --plan "$W/plan/plan.json" >"$W/r3.txt"
grep -q "deviation from the plan: participant p00001 excluded without a flag of the plan's exclusion rules" "$W/r3.txt" ||
  fail "an exclusion beyond the rules not flagged: $(cat "$W/r3.txt")"
grep -q "another N: 2 participants analysed, 3 planned" "$W/r3.txt" || fail "N after the exclusion"
"$TAVA" export --db "$W/tava.db" --study publish-test --include loadtest --excluded --out "$W/with-excluded" >/dev/null
[ "$(grep -c '^publish-test,p00001,' "$W/with-excluded/missions.csv")" = 3 ] || fail "--excluded: p00001's missions missing"
[ "$(grep -c '^publish-test,p00001,' "$W/excluded/missions.csv" || true)" = 0 ] || fail "p00001's missions exported"

# bad input: an unknown study names the option and the value
set +e
"$TAVA" export --db "$W/tava.db" --study nope --out "$W/x" >"$W/bad.txt" 2>&1
rc=$?
set -e
[ "$rc" = 2 ] && grep -q -- "--study: 'nope'" "$W/bad.txt" || fail "export --study nope: exit $rc, $(cat "$W/bad.txt")"
echo "publish_test: ok"
