#!/usr/bin/env bash
# deploy.restore: `tava backup` while participants play, more answers after it, a `kill -9` of the server (its
# -wal and -shm left behind), then `tava restore`: refused while the server runs (exit 3, naming its pid);
# afterwards the database passes PRAGMA integrity_check and holds every row of the backup, byte for byte, and
# the server starts on it. Also: the admin token of --admin-token-file is never printed. With
# TAVA_TEST_POSTGRES_URL, the same on a PostgreSQL database of its own (pg_dump, pg_restore): refused while a
# server is connected, afterwards exactly the backup's participants and trial rows.
#
#   tests/deploy/restore_test.sh TAVA_BINARY PYTHON
set -euo pipefail
TAVA=$(realpath "$1")
PY=${2:-python3}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
W=$(mktemp -d /tmp/tava-restore.XXXXXX)
pid=
pg_db=
DB=$W/tava.db
cleanup() {
  local rc=$?
  [ -n "$pid" ] && kill -9 "$pid" 2>/dev/null || true
  [ -n "$pg_db" ] && psql "$TAVA_TEST_POSTGRES_URL" -qc "DROP DATABASE IF EXISTS $pg_db WITH (FORCE)" >/dev/null 2>&1 || true
  if [ "$rc" -ne 0 ]; then
    echo "restore_test: FAILED; logs:" >&2
    tail -n 20 "$W"/*.txt >&2 2>/dev/null || true
  fi
  rm -rf "$W"
  exit "$rc"
}
trap cleanup EXIT
fail() { echo "restore_test: FAIL: $*" >&2; exit 1; }
port=19180
while (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; do port=$((port + 1)); done

# exp2 without its real waits (the server holds them: a load test would wait 16 s per deployment)
printf 'base = "exp2"\n\n[testbed]\ndeploy_wait_s = 0\nsearch_wait_s = 0\n' >"$W/exp2-no-waits.toml"
start() {
  "$TAVA" serve --study "$W/exp2-no-waits.toml" --db "$DB" --port "$port" --web "$ROOT/web" --admin-token-file "$W/admin-token" \
    >"$W/serve.txt" 2>&1 &
  pid=$!
  for _ in $(seq 1 100); do curl -s -o /dev/null "http://127.0.0.1:$port/api/health" && return 0; sleep 0.1; done
  fail "tava serve did not start"
}
play() {  # play N: N simulated participants through the API, every acknowledged row checked in the database
  "$TAVA" loadtest --url "http://127.0.0.1:$port" --participants "$1" --study "$W/exp2-no-waits.toml" --seed "$2" \
    --admin-token "$(cat "$W/admin-token")" --db "$DB" >"$W/loadtest.txt" 2>&1 ||
    { cat "$W/loadtest.txt"; fail "loadtest"; }
}

start
token=$(cat "$W/admin-token")
[ "${#token}" -ge 32 ] || fail "--admin-token-file made no token: '$token'"
[ "$(stat -c %a "$W/admin-token")" = 600 ] || fail "the token file is not mode 600"
grep -q "admin token: *in $W/admin-token" "$W/serve.txt" || fail "the start-up lines do not name the token file"
if grep -qF "$token" "$W/serve.txt"; then fail "the admin token is printed"; fi

play 3 1
"$TAVA" backup --db "$W/tava.db" --out "$W/backup.db" --json >"$W/backup.json"
play 2 2  # after the backup: answers the restore must drop
[ -s "$W/tava.db-wal" ] || fail "no -wal beside the live database"

set +e
"$TAVA" restore --from "$W/backup.db" --db "$W/tava.db" >"$W/refused.txt" 2>&1
rc=$?
set -e
[ "$rc" = 3 ] || { cat "$W/refused.txt"; fail "restore while the server runs: exit $rc, expected 3"; }
grep -q "is open in process $pid" "$W/refused.txt" || fail "the refusal does not name the server's pid: $(cat "$W/refused.txt")"

kill -9 "$pid"
wait "$pid" 2>/dev/null || true
pid=
[ -s "$W/tava.db-wal" ] && [ -e "$W/tava.db-shm" ] || fail "kill -9 left no -wal/-shm (nothing to test)"
"$TAVA" restore --from "$W/backup.db" --db "$W/tava.db" --json >"$W/restore.json" || fail "restore after kill -9"
[ ! -e "$W/tava.db-wal" ] && [ ! -e "$W/tava.db-shm" ] || fail "the stale -wal/-shm are still there"

"$PY" - "$W" <<'CHECK' || fail "the restored database"
import json, sqlite3, sys
w = sys.argv[1]
backup, restore = (json.load(open(f"{w}/{n}.json")) for n in ("backup", "restore"))
assert restore["integrity_before"] == "ok" and restore["integrity_after"] == "ok", restore
assert sorted(restore["removed"]) == sorted([f"{w}/tava.db-shm", f"{w}/tava.db-wal"]), restore["removed"]
assert (restore["participants"], restore["trials"]) == (backup["participants"], backup["trials"]) == (3, 3 * 3 * 40), \
    (backup, restore)
a = sqlite3.connect(f"file:{w}/backup.db?mode=ro", uri=True)
b = sqlite3.connect(f"file:{w}/tava.db?mode=ro", uri=True)
assert b.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
tables = [r[0] for r in a.execute("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name")]
assert "trials" in tables and "participants" in tables, tables
for t in tables:  # every column in the order (some tables are WITHOUT ROWID)
    n = len(a.execute(f'SELECT * FROM "{t}" LIMIT 0').description)
    order = ", ".join(str(i) for i in range(1, n + 1))
    rows_a = a.execute(f'SELECT * FROM "{t}" ORDER BY {order}').fetchall()
    rows_b = b.execute(f'SELECT * FROM "{t}" ORDER BY {order}').fetchall()
    assert rows_a == rows_b and (t != "trials" or len(rows_a) == backup["trials"]), t
print(f"restore_test: {len(tables)} tables equal to the backup's, {backup['trials']} trial rows")
CHECK

start  # the server on the restored database: the participants of the backup, not the two after it
n=$(curl -s -H "Authorization: Bearer $token" "http://127.0.0.1:$port/api/admin/export/participants.csv?include=loadtest" | tail -n +2 | wc -l)
[ "$n" = 3 ] || fail "the server on the restored database lists $n participants, expected 3"
kill "$pid"; wait "$pid" 2>/dev/null || true; pid=

if [ -n "${TAVA_TEST_POSTGRES_URL:-}" ]; then
  pg_db=tava_restore_$$
  psql "$TAVA_TEST_POSTGRES_URL" -qc "CREATE DATABASE $pg_db" >/dev/null
  DB=${TAVA_TEST_POSTGRES_URL%/*}/$pg_db
  count() { psql "$DB" -Atc "SELECT (SELECT COUNT(*) FROM participants) || ' ' || (SELECT COUNT(*) FROM trials)"; }
  start
  play 2 3
  "$TAVA" backup --db "$DB" --out "$W/pg.dump" >/dev/null
  play 1 4
  [ "$(count)" = "3 360" ] || fail "PostgreSQL before the restore: $(count)"
  set +e
  "$TAVA" restore --from "$W/pg.dump" --db "$DB" >"$W/refused.txt" 2>&1
  rc=$?
  set -e
  [ "$rc" = 3 ] && grep -q "other client(s) are connected" "$W/refused.txt" ||
    fail "PostgreSQL restore while the server runs: exit $rc, $(cat "$W/refused.txt")"
  kill "$pid"; wait "$pid" 2>/dev/null || true; pid=
  "$TAVA" restore --from "$W/pg.dump" --db "$DB" --json >"$W/pg-restore.json" 2>"$W/pg-restore.txt" ||
    { cat "$W/pg-restore.txt"; fail "PostgreSQL restore"; }
  grep -q '"integrity_after":"pg_restore exit 0"' "$W/pg-restore.json" || fail "PostgreSQL restore: $(cat "$W/pg-restore.json")"
  [ "$(count)" = "2 240" ] || fail "PostgreSQL after the restore: $(count), expected the backup's 2 participants, 240 trial rows"
  start
  n=$(curl -s -H "Authorization: Bearer $token" "http://127.0.0.1:$port/api/admin/export/participants.csv?include=loadtest" | tail -n +2 | wc -l)
  [ "$n" = 2 ] || fail "the server on the restored PostgreSQL database lists $n participants, expected 2"
  kill "$pid"; wait "$pid" 2>/dev/null || true; pid=
  echo "restore_test: PostgreSQL: restored the backup's 2 participants and 240 trial rows"
else
  echo "restore_test: PostgreSQL part skipped (TAVA_TEST_POSTGRES_URL unset)"
fi
echo "restore_test: 1 passed, 0 failed"
