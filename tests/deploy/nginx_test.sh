#!/usr/bin/env bash
# docs/deploy.md followed on loopback: Debian's nginx as the TLS-terminating reverse proxy of docs/deploy/nginx.conf
# (a self-signed certificate made here) in front of `tava serve`. Checks: simulated participants play the whole
# study through the proxy and every acknowledged row is stored (tava loadtest, over HTTPS); the admin event
# stream passes unbuffered; the client address the server records (its access log) is the forwarded one only
# when the proxy is trusted, and a client's forged X-Forwarded-For or Forwarded changes neither it nor the
# enrolment rate limit; the admin link becomes an HttpOnly cookie and no log holds its token; tava serve's own
# HTTPS.
#
#   tests/deploy/nginx_test.sh TAVA_BINARY       (exit 77: nginx or openssl missing, reported as skipped)
set -euo pipefail
TAVA=$(realpath "$1")
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
command -v nginx >/dev/null || { echo "nginx_test: nginx not installed (scripts/install-deps.sh installs it)"; exit 77; }
command -v openssl >/dev/null || { echo "nginx_test: openssl not installed"; exit 77; }
W=$(mktemp -d /tmp/tava-nginx.XXXXXX)
pids=()
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  [ -f "$W/nginx.pid" ] && kill "$(cat "$W/nginx.pid")" 2>/dev/null || true
  wait 2>/dev/null || true
  if [ "$rc" -ne 0 ]; then
    echo "nginx_test: FAILED; logs:" >&2
    tail -n 20 "$W"/*.log "$W"/*.txt >&2 2>/dev/null || true
  fi
  rm -rf "$W"
  exit "$rc"
}
trap cleanup EXIT
fail() { echo "nginx_test: FAIL: $*" >&2; exit 1; }

free_port() {  # a free loopback port from $1 on
  local p=$1
  while (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; do p=$((p + 1)); done
  echo "$p"
}
TAVA_PORT=$(free_port 19080)
HTTPS_PORT=$(free_port $((TAVA_PORT + 1)))
HTTP_PORT=$(free_port $((HTTPS_PORT + 1)))
ADMIN=nginx-test-admin-token-0123456789

openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 -addext subjectAltName=IP:127.0.0.1 \
  -keyout "$W/key.pem" -out "$W/cert.pem" >/dev/null 2>&1

# The documented site, with its three placeholders replaced.
sed -e "s|server 127.0.0.1:8080;|server 127.0.0.1:$TAVA_PORT;|" \
    -e "s|listen 443 ssl http2;|listen 127.0.0.1:$HTTPS_PORT ssl http2;|" \
    -e "s|listen 80;|listen 127.0.0.1:$HTTP_PORT;|" \
    -e "s|/etc/letsencrypt/live/study.example.org/fullchain.pem|$W/cert.pem|" \
    -e "s|/etc/letsencrypt/live/study.example.org/privkey.pem|$W/key.pem|" \
    -e "s|/var/log/nginx/tava.access.log|$W/site-access.log|" \
    "$ROOT/docs/deploy/nginx.conf" > "$W/site.conf"
grep -q "127.0.0.1:$TAVA_PORT" "$W/site.conf" && grep -q "$W/cert.pem" "$W/site.conf" && grep -q "$W/site-access.log" "$W/site.conf" || fail "docs/deploy/nginx.conf changed: the substitutions no longer apply"
mkdir -p "$W/tmp"
cat > "$W/nginx.conf" <<CONF
$( [ "$(id -u)" -eq 0 ] && echo "user root;" )
worker_processes 1;
daemon on;
pid $W/nginx.pid;
error_log $W/nginx-error.log warn;
events { worker_connections 1024; }
http {
  access_log $W/nginx-access.log;
  client_body_temp_path $W/tmp/body;
  proxy_temp_path $W/tmp/proxy;
  fastcgi_temp_path $W/tmp/fastcgi;
  uwsgi_temp_path $W/tmp/uwsgi;
  scgi_temp_path $W/tmp/scgi;
  include $W/site.conf;
}
CONF
nginx -t -c "$W/nginx.conf" -p "$W" >"$W/nginx-t.log" 2>&1 || { cat "$W/nginx-t.log"; fail "nginx -t"; }
nginx -c "$W/nginx.conf" -p "$W"

# exp2 without its real waits (the server holds them: a load test would wait 16 s per deployment)
printf 'base = "exp2"\n\n[testbed]\ndeploy_wait_s = 0\nsearch_wait_s = 0\n' >"$W/exp2-no-waits.toml"

start_tava() {  # start_tava LOG [extra options]: tava serve in the background, waits until it answers
  local log=$1; shift
  "$TAVA" serve --study "$W/exp2-no-waits.toml" --db "$W/tava.db" --host 127.0.0.1 --port "$TAVA_PORT" --web "$ROOT/web" \
    --admin-token "$ADMIN" --access-log "$W/$log" "$@" >"$W/serve-${log%.log}.txt" 2>&1 &
  TAVA_PID=$!
  pids+=("$TAVA_PID")
  local scheme=http
  case " $* " in *" --tls-cert "*) scheme=https ;; esac
  for _ in $(seq 1 100); do
    curl -s -o /dev/null --cacert "$W/cert.pem" "$scheme://127.0.0.1:$TAVA_PORT/api/health" && return 0
    sleep 0.1
  done
  fail "tava serve did not start"
}
stop_tava() { kill "$TAVA_PID"; wait "$TAVA_PID" 2>/dev/null || true; }
via_proxy() { curl -s --cacert "$W/cert.pem" --interface 127.0.0.3 "$@"; }
last_client() { tail -n 1 "$W/$1" | sed -E 's/.*"client":"([^"]*)".*/\1/'; }

# 1. Trusted proxy.
start_tava trusted.log --trusted-proxy 127.0.0.1 --public-url "https://127.0.0.1:$HTTPS_PORT"
grep -q "participant link: https://127.0.0.1:$HTTPS_PORT/s/" "$W/serve-trusted.txt" || fail "--public-url not in the printed links"
[ "$(curl -s -o /dev/null -w '%{http_code} %{redirect_url}' "http://127.0.0.1:$HTTP_PORT/s/x")" = "301 https://127.0.0.1/s/x" ] ||
  [ "$(curl -s -o /dev/null -w '%{http_code}' "http://127.0.0.1:$HTTP_PORT/s/x")" = "301" ] || fail "plain HTTP does not redirect"
health=$(via_proxy -D "$W/headers" "https://127.0.0.1:$HTTPS_PORT/api/health")
[ "$health" = '{"devices":"any","ok":true,"studies":["exp2-uninformed"],"study":"exp2-uninformed"}' ] || fail "health through the proxy: $health"
grep -qi "strict-transport-security: max-age=31536000" "$W/headers" || fail "no HSTS through the proxy"
sleep 1.2  # the access log is flushed with the first line a second after the last flush
via_proxy -o /dev/null "https://127.0.0.1:$HTTPS_PORT/api/health"
[ "$(last_client trusted.log)" = "127.0.0.3" ] || fail "trusted proxy: recorded $(last_client trusted.log), expected the forwarded 127.0.0.3"
sleep 1.2
via_proxy -o /dev/null -H "X-Forwarded-For: 6.6.6.6" "https://127.0.0.1:$HTTPS_PORT/api/health"
[ "$(last_client trusted.log)" = "127.0.0.3" ] || fail "a forged X-Forwarded-For was believed: $(last_client trusted.log)"
sleep 1.2
curl -s -o /dev/null -H "X-Forwarded-For: 6.6.6.6" --interface 127.0.0.3 "http://127.0.0.1:$TAVA_PORT/api/health"
[ "$(last_client trusted.log)" = "127.0.0.3" ] || fail "X-Forwarded-For believed from a client that is no proxy"

# The admin event stream through the proxy: an enrolment's event arrives at once.
via_proxy -N --max-time 4 -H "Authorization: Bearer $ADMIN" "https://127.0.0.1:$HTTPS_PORT/api/admin/events" >"$W/events.txt" &
events_pid=$!
sleep 1
via_proxy -o /dev/null -X POST -H 'Content-Type: application/json' -d '{}' "https://127.0.0.1:$HTTPS_PORT/api/studies/exp2-uninformed/enroll"
sleep 0.5
grep -q "event: participant" "$W/events.txt" || fail "the event stream through the proxy is buffered: $(cat "$W/events.txt")"
wait "$events_pid" 2>/dev/null || true

# Simulated participants play the whole study through the proxy; then every acknowledged row is checked.
"$TAVA" loadtest --url "https://127.0.0.1:$HTTPS_PORT" --ca-cert "$W/cert.pem" --participants 4 --study "$W/exp2-no-waits.toml" \
  --admin-token "$ADMIN" --db "$W/tava.db" >"$W/loadtest.log" 2>&1 || { cat "$W/loadtest.log"; fail "loadtest through the proxy"; }
grep -q "4 finished the study" "$W/loadtest.log" || { cat "$W/loadtest.log"; fail "not every participant finished"; }
[ "$(grep -c 'OK, exactly the acknowledged rows' "$W/loadtest.log")" = 2 ] || { cat "$W/loadtest.log"; fail "stored rows"; }
stop_tava

# Forged Forwarded and X-Forwarded-For through the proxy: with bursts of 3 enrolments per address, the 4th of
# 127.0.0.3 is refused whatever it claims, another client still enrols, and every recorded address is a real one.
start_tava forged.log --trusted-proxy 127.0.0.1 --enroll-rate 1 --enroll-burst 3
codes=""
for i in 1 2 3 4 5 6; do
  codes+="$(via_proxy -o /dev/null -w '%{http_code}' -X POST -H 'Content-Type: application/json' \
    -H "Forwarded: for=10.0.1.$i" -H "X-Forwarded-For: 10.0.2.$i" -d '{}' \
    "https://127.0.0.1:$HTTPS_PORT/api/studies/exp2-uninformed/enroll") "
done
[ "$codes" = "200 200 200 429 429 429 " ] || fail "forged proxy headers escaped the enrolment limit: $codes"
other=$(curl -s -o /dev/null -w '%{http_code}' --cacert "$W/cert.pem" --interface 127.0.0.4 -X POST \
  -H 'Content-Type: application/json' -d '{}' "https://127.0.0.1:$HTTPS_PORT/api/studies/exp2-uninformed/enroll")
[ "$other" = 200 ] || fail "another participant could not enrol: $other"

# A one-time login link through the proxy (made with the admin token, as tava serve prints one): 303 to /admin
# with an HttpOnly, Secure session cookie that then authorises.
link=$(curl -s --cacert "$W/cert.pem" --interface 127.0.0.4 -X POST -H "Authorization: Bearer $ADMIN" \
  -H 'Content-Type: application/json' -d '{}' "https://127.0.0.1:$HTTPS_PORT/api/admin/login-link" |
  sed -E 's/.*"path":"([^"]*)".*/\1/')
case "$link" in /admin\?login=*) ;; *) fail "no login link: $link" ;; esac
curl -s -o /dev/null -D "$W/link-headers" --cacert "$W/cert.pem" --interface 127.0.0.4 "https://127.0.0.1:$HTTPS_PORT$link"
grep -qi "^location: /admin\s*$" "$W/link-headers" || fail "the login link does not lose its code: $(cat "$W/link-headers")"
grep -qi "^set-cookie: tava_admin=[0-9a-f]*; Path=/; Max-Age=28800; HttpOnly; SameSite=Strict; Secure" "$W/link-headers" ||
  fail "no HttpOnly Secure session cookie: $(cat "$W/link-headers")"
cookie=$(grep -i "^set-cookie:" "$W/link-headers" | sed -E 's/^[^:]*: *([^;]*);.*/\1/')
admin=$(curl -s -o /dev/null -w '%{http_code}' --cacert "$W/cert.pem" -H "Cookie: $cookie" "https://127.0.0.1:$HTTPS_PORT/api/admin/participants")
[ "$admin" = 200 ] || fail "the session cookie is not accepted: $admin"
stop_tava
if grep -v '"client":"127.0.0.[134]"' "$W/forged.log"; then fail "a forged address was recorded"; fi
[ "$(grep -c '"status":429' "$W/forged.log")" = 3 ] || fail "the access log does not show the 3 refusals"
grep -q '"GET /admin HTTP/[0-9.]*" 303' "$W/site-access.log" || fail "nginx's access log misses the admin link: $(cat "$W/site-access.log")"
for log in site-access.log nginx-access.log nginx-error.log forged.log; do
  if grep -q "$ADMIN" "$W/$log"; then fail "$log holds the admin token"; fi
done

# 2. The same proxy, not trusted: the recorded address is the proxy's.
start_tava untrusted.log
via_proxy -o /dev/null "https://127.0.0.1:$HTTPS_PORT/api/health"
stop_tava
[ "$(last_client untrusted.log)" = "127.0.0.1" ] || fail "untrusted proxy: recorded $(last_client untrusted.log), expected the proxy's 127.0.0.1"

# 3. tava serve's own HTTPS (no proxy).
start_tava tls.log --tls-cert "$W/cert.pem" --tls-key "$W/key.pem"
[ "$(curl -s --cacert "$W/cert.pem" "https://127.0.0.1:$TAVA_PORT/api/health")" = '{"devices":"any","ok":true,"studies":["exp2-uninformed"],"study":"exp2-uninformed"}' ] || fail "tava serve --tls-cert"
stop_tava
echo "nginx_test: 1 passed, 0 failed"
