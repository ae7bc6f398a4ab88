#!/usr/bin/env bash
# One closed-loop (or paced) `tava loadtest` run against a given server binary, for interleaved old/new
# comparisons (bench/README.md): a fresh SQLite database, 200 participants, the load from LOAD_BIN (default: this
# build's tava), then requests/s, the answers' p50/p95/p99 and the server's CPU per request (utime + stime).
#
#   bench/loadtest_ab.sh SERVER_BIN THINK_MS SECONDS [extra tava serve options, e.g. --enroll-rate 0]
set -euo pipefail
SBIN=$1; THINK=$2; DUR=$3; shift 3
LBIN=${LOAD_BIN:-$(dirname "$0")/../build/apps/tava/tava}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
W=$(mktemp -d /tmp/tava-ab.XXXXXX)
PORT=${PORT:-18804}
"$SBIN" serve --study exp2 --db "$W/tava.db" --port "$PORT" --web "$ROOT/web" --admin-token bench-admin-token-0123456789abcdef "$@" >"$W/serve.log" 2>&1 &
SP=$!
sleep 1
"$LBIN" loadtest --url "http://127.0.0.1:$PORT" --participants 200 --study exp2 --think-ms "$THINK" --duration "$DUR" \
  --admin-token bench-admin-token-0123456789abcdef >"$W/loadtest.log" 2>&1 || true
TICKS=$(awk '{print $14 + $15}' "/proc/$SP/stat")
kill "$SP"; wait "$SP" 2>/dev/null || true
REQ=$(grep -o '[0-9]* requests (' "$W/loadtest.log" | grep -o '^[0-9]*')
HZ=$(getconf CLK_TCK)
echo "$SBIN: $(head -1 "$W/loadtest.log" | grep -o '[0-9]* per s'), $(grep -E '^  answers' "$W/loadtest.log" | awk '{print "answers p50/p95/p99 " $3 "/" $4 "/" $5 " ms"}'), server CPU $(awk -v t="$TICKS" -v r="$REQ" -v hz="$HZ" 'BEGIN {printf "%.3f", t * 1000 / hz / r}') ms/request"
rm -rf "$W"
