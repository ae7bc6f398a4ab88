#!/usr/bin/env bash
# deploy.guide: docs/deploy.md executed. As root on a machine without systemd (CI): builds the Debian package
# of this build (section 1's cpack), then runs every `sh` block of the guide from section 2 on, in order, in one
# shell, literally, except the blocks whose paragraph says *not run* (certbot). The machine's own commands are
# stood in for by functions of that shell: `sudo [-u USER]` runs the command (as USER through setpriv);
# `systemctl start|enable --now|stop|restart tava` runs or stops the installed unit's ExecStart line as its
# User=, in its WorkingDirectory=, with its EnvironmentFile=, its output kept as the "journal";
# `systemctl reload|start|stop nginx` starts, reloads or stops Debian's nginx; `journalctl -u tava` prints that
# journal; `curl` resolves the guide's domain to 127.0.0.1 and trusts the self-signed certificate of 4.b.
# Between the blocks the test checks what the guide promises: the package's files, user and modes; the study
# through nginx over HTTPS (health, the participant page and its vendor files, an enrolment stored); no admin
# token in the journal; the backup in /var/backups/tava; the cron line's command; the restore giving back the
# backup's rows. At the end it purges the package and removes what the guide made.
#
#   tests/deploy/guide_test.sh BUILD_DIR      (exit 77, skipped: not root, or neither CI=true nor
#                                              TAVA_SYSTEM_TESTS=1; outside CI also when tava is installed
#                                              here or a port of 80, 443, 8080 is taken — in CI that fails)
set -euo pipefail
BUILD=$(realpath "$1")
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
GUIDE=$ROOT/docs/deploy.md
skip() { echo "guide_test: skipped: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "needs root (it installs the package)"
[ "${CI:-}" = true ] || [ "${TAVA_SYSTEM_TESTS:-}" = 1 ] || skip "changes this machine: runs in CI, or with TAVA_SYSTEM_TESTS=1"
# In CI the machine must allow the test (a skip there would hide it): a precondition that fails, fails it.
unmet() { [ "${CI:-}" = true ] && { echo "guide_test: FAIL: $*" >&2; exit 1; }; skip "$@"; }
dpkg-query -W -f='${Status}' tava 2>/dev/null | grep -q "install ok" && unmet "the package tava is installed on this machine"
[ -e /var/lib/tava ] && unmet "/var/lib/tava exists on this machine"
command -v nginx >/dev/null || unmet "nginx not installed (scripts/install-deps.sh test)"
# Debian's nginx package starts nginx where it can (sysvinit): the guide's own configuration of it follows.
if [ -f /run/nginx.pid ] && kill -0 "$(cat /run/nginx.pid)" 2>/dev/null; then
  nginx -s quit
  for _ in $(seq 1 50); do [ -f /run/nginx.pid ] || break; sleep 0.1; done
fi
for port in 80 443 8080; do
  (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null && unmet "port $port is in use"
done

W=$(mktemp -d /tmp/tava-guide.XXXXXX)
export GUIDE_W=$W
had_default=0
[ -e /etc/nginx/sites-enabled/default ] && had_default=1
cleanup() {
  local rc=$?
  set +e
  [ -f "$W/tava.pid" ] && kill "$(cat "$W/tava.pid")" 2>/dev/null
  nginx -s quit 2>/dev/null
  if [ "$rc" -ne 0 ]; then
    echo "guide_test: FAILED; the last block's output and the journal:" >&2
    tail -n 30 "$W"/block-*.txt "$W/journal.txt" >&2 2>/dev/null
  fi
  apt-get purge -y -qq tava >/dev/null 2>&1
  rm -f /etc/nginx/sites-enabled/tava /etc/nginx/sites-available/tava /etc/cron.d/tava /etc/ssl/certs/tava.pem \
    /etc/ssl/private/tava.key /var/log/nginx/tava.access.log
  [ "$had_default" = 1 ] && ln -sf /etc/nginx/sites-available/default /etc/nginx/sites-enabled/default
  rm -rf /var/lib/tava /var/backups/tava /var/log/tava /etc/tava
  getent passwd tava >/dev/null && deluser --system --quiet tava >/dev/null 2>&1
  getent group tava >/dev/null && delgroup --system --quiet tava >/dev/null 2>&1
  rm -rf "$W"
  exit "$rc"
}
trap cleanup EXIT
fail() { echo "guide_test: FAIL: $*" >&2; exit 1; }

# The guide's sh blocks, one file each, with whether their paragraph says *not run*.
awk -v dir="$W" '
  /^```sh$/ { n++; inblock = 1; file = sprintf("%s/block-%02d.sh", dir, n); printf "" > file;
              if ((para != "" ? para : last) ~ /\*not run\*/) print n > (dir "/not-run"); next }
  /^```/ && inblock { inblock = 0; close(file); para = ""; next }
  inblock { print > file; next }
  /^$/ { if (para != "") last = para; para = ""; next }
  { para = para " " $0 }
' "$GUIDE"
blocks=$(find "$W" -name 'block-*.sh' | sort)
[ "$(echo "$blocks" | wc -l)" -ge 9 ] || fail "docs/deploy.md has fewer sh blocks than the test knows"

# Section 1: this build's package. The guide's block must be the one the test stands for.
first=$(echo "$blocks" | head -n 1)
diff <(printf '%s\n' "scripts/install-deps.sh run build" "cmake --preset release -B build && cmake --build build -j 2" \
  "(cd build && cpack -G DEB)") "$first" >/dev/null || fail "section 1 of the guide changed: $(cat "$first")"
(cd "$BUILD" && cpack -G DEB -B "$W/packages" >"$W/cpack.txt" 2>&1) || { cat "$W/cpack.txt"; fail "cpack -G DEB"; }
deb=$W/packages/tava_0.1.0_amd64.deb
[ -f "$deb" ] && [ -f "$W/packages/tava-dev_0.1.0_amd64.deb" ] || fail "cpack made: $(ls "$W/packages")"
dpkg-deb -f "$deb" Depends | grep -q "libsqlite3-0" || fail "Depends computed without the shared libraries: $(dpkg-deb -f "$deb" Depends)"
dpkg-deb -c "$deb" >"$W/contents.txt"
for f in ./usr/bin/tava ./usr/share/tava/web/participant/index.html ./usr/share/tava/web/vendor/jspsych.js \
  ./usr/lib/systemd/system/tava.service ./usr/share/tava/deploy/nginx.conf ./usr/share/tava/deploy/study.toml; do
  grep -q " $f$" "$W/contents.txt" || fail "the package lacks $f"
done
if grep -q "\.a$\|/include/" "$W/contents.txt"; then fail "the server package holds the development files"; fi
cp "$deb" "$W/"

# The stand-ins for the machine's commands (see the top).
cat >"$W/shims.sh" <<'SHIMS'
unit=/usr/lib/systemd/system/tava.service
unit_key() { sed -n "s/^$1=-\{0,1\}//p" "$unit"; }
start_tava() {
  local user env wd cmd
  user=$(unit_key User) env=$(unit_key EnvironmentFile) wd=$(unit_key WorkingDirectory) cmd=$(unit_key ExecStart)
  (cd "$wd" && set -a && . "$env" && set +a &&
    exec setpriv --reuid="$user" --regid="$user" --init-groups -- bash -c "exec $cmd") >>"$GUIDE_W/journal.txt" 2>&1 &
  echo $! >"$GUIDE_W/tava.pid"
  for _ in $(seq 1 100); do
    command curl -s -o /dev/null http://127.0.0.1:8080/api/health && return 0
    kill -0 "$(cat "$GUIDE_W/tava.pid")" 2>/dev/null || { echo "tava.service: exited" >&2; return 1; }
    sleep 0.1
  done
  return 1
}
stop_tava() {
  local pid
  pid=$(cat "$GUIDE_W/tava.pid")
  kill -TERM "$pid" && while kill -0 "$pid" 2>/dev/null; do sleep 0.1; done
  rm -f "$GUIDE_W/tava.pid"
}
systemctl() {
  case "$*" in
    "enable --now tava" | "start tava") start_tava ;;
    "stop tava") stop_tava ;;
    "restart tava") stop_tava && start_tava ;;
    "reload nginx" | "start nginx") if [ -f /run/nginx.pid ] && kill -0 "$(cat /run/nginx.pid)" 2>/dev/null; then nginx -s reload; else nginx; fi ;;
    "stop nginx") nginx -s quit ;;
    "daemon-reload") ;;
    *) echo "guide_test: systemctl $* has no stand-in" >&2; return 1 ;;
  esac
}
journalctl() { [ "$1 $2 $3" = "-u tava -n" ] && tail -n "$4" "$GUIDE_W/journal.txt"; }
sudo() {
  if [ "$1" = -u ]; then
    local user=$2
    shift 2
    setpriv --reuid="$user" --regid="$user" --init-groups -- "$@"
  else
    "$@"
  fi
}
curl() { command curl --resolve study.example.org:443:127.0.0.1 --resolve study.example.org:80:127.0.0.1 --cacert /etc/ssl/certs/tava.pem "$@"; }
SHIMS

n_blocks=$(echo "$blocks" | wc -l)
block_of() {  # block_of TEXT: the number of the block holding TEXT
  grep -l -F -- "$1" "$W"/block-*.sh | head -n 1 | sed -E 's/.*block-0*([0-9]+)\.sh/\1/'
}
b_check=$(block_of 'api/health')
b_accounts=$(block_of 'tava accounts add')
b_backup=$(block_of 'tava backup --db')
b_cron=$(block_of '/etc/cron.d/tava')
b_restore=$(block_of 'tava restore')
[ -n "$b_check" ] && [ -n "$b_accounts" ] && [ -n "$b_backup" ] && [ -n "$b_cron" ] && [ -n "$b_restore" ] || fail "a section of the guide is missing"

# Sections 2 to 6 in one shell (DOMAIN set in one block is used by the next; set -e: the first failing command
# stops it): driver.sh sources each block, with the test's checks (functions of shims.sh) between them.
cat >"$W/driver.sh" <<DRIVER
set -eo pipefail
cd "$W"
. "$W/shims.sh"
GUIDE_W=$W
DRIVER
for ((n = 2; n <= n_blocks; n++)); do
  f=$(printf '%s/block-%02d.sh' "$W" "$n")
  if grep -qx "$n" "$W/not-run" 2>/dev/null; then
    echo "guide_test: block $n not run (the guide says *not run*): $(head -n 1 "$f" | cut -c 1-70)…"
    continue
  fi
  [ "$n" = "$b_backup" ] && echo "after_live" >>"$W/driver.sh"
  [ "$n" = "$b_restore" ] && echo "before_restore" >>"$W/driver.sh"
  printf 'echo "+ block %d: %s" >&2\n. %s >%s 2>&1\n' "$n" "$(head -n 1 "$f" | cut -c 1-60 | tr -d '"$`\\')" "$f" \
    "${f%.sh}.txt" >>"$W/driver.sh"
done
echo "after_restore" >>"$W/driver.sh"

# The test's checks, called by the driver between the guide's blocks.
cat >>"$W/shims.sh" <<CHECKS
fail() { echo "guide_test: FAIL: \$*" >&2; exit 1; }
enrol() {
  curl -s -X POST -H 'Content-Type: application/json' -d '{}' https://study.example.org/api/studies/exp2-uninformed/enroll
}
participants() { python3 -c "import sqlite3,sys; print(sqlite3.connect('file:' + sys.argv[1] + '?mode=ro', uri=True).execute('SELECT COUNT(*) FROM participants').fetchone()[0])" "\$1"; }
after_live() {
  # The package's user, folders and modes.
  getent passwd tava | grep -q ':/var/lib/tava:/usr/sbin/nologin\$' || fail "user tava: \$(getent passwd tava)"
  [ "\$(stat -c '%U:%G %a' /etc/tava)" = "root:tava 750" ] || fail "/etc/tava: \$(stat -c '%U:%G %a' /etc/tava)"
  for f in study.toml admin-token tava.env; do
    [ "\$(stat -c '%U:%G %a' /etc/tava/\$f)" = "root:tava 640" ] || fail "/etc/tava/\$f: \$(stat -c '%U:%G %a' /etc/tava/\$f)"
  done
  for d in /var/lib/tava /var/backups/tava /var/log/tava; do
    [ "\$(stat -c '%U:%G %a' \$d)" = "tava:tava 750" ] || fail "\$d: \$(stat -c '%U:%G %a' \$d)"
  done
  # Section 5's answers.
  [ "\$(head -n 1 $W/block-$(printf %02d "$b_check").txt)" = '{"devices":"any","ok":true,"studies":["exp2-uninformed"],"study":"exp2-uninformed"}200' ] ||
    fail "section 5: \$(cat $W/block-$(printf %02d "$b_check").txt)"
  token=\$(cat /etc/tava/admin-token)
  [ "\${#token}" = 48 ] || fail "the package's admin token has \${#token} characters"
  grep -q "participant link: https://study.example.org/s/exp2-uninformed" $W/journal.txt || fail "no participant link in the journal"
  grep -q "admin page: *https://study.example.org/admin?login=[0-9a-f]\\{64\\} (one-time login link" $W/journal.txt ||
    fail "the journal has no one-time login link"
  grep -q "admin token: *in /etc/tava/admin-token" $W/journal.txt || fail "the journal does not name the admin token's file"
  # Section 5's first owner account: a one-time password printed once, the account stored.
  grep -q "tava accounts: added owner 'alice'; its one-time password" $W/block-$(printf %02d "$b_accounts").txt ||
    fail "the first owner account: \$(cat $W/block-$(printf %02d "$b_accounts").txt)"
  if grep -qF "\$token" $W/journal.txt /var/log/tava/access.log; then fail "the admin token is in the journal or the access log"; fi
  # The participant page's vendor files, through nginx.
  [ "\$(curl -s -o /dev/null -w '%{http_code}' https://study.example.org/static/vendor/jspsych.js)" = 200 ] || fail "jsPsych through nginx"
  [ "\$(curl -s -o /dev/null -w '%{http_code}' http://study.example.org/s/exp2-uninformed)" = 301 ] || fail "plain HTTP does not redirect"
  # A participant enrols through nginx; the admin API answers with the token of the file.
  enrol | grep -q '"token"' || fail "enrolment through nginx"
  [ "\$(curl -s -H "Authorization: Bearer \$token" https://study.example.org/api/admin/export/participants.csv | tail -n +2 | wc -l)" = 1 ] ||
    fail "the admin export through nginx"
  echo "guide_test: checked: the package's user, folders and modes; the study live through nginx over HTTPS; no admin token in the journal" >&2
}
before_restore() {
  ls /var/backups/tava/tava-*.db >/dev/null || fail "no backup in /var/backups/tava"
  [ "\$(stat -c %U \$(ls -t /var/backups/tava/tava-*.db | head -n 1))" = tava ] || fail "the backup is not the service user's"
  # The cron line's command, as its user (cron's % escapes undone).
  line=\$(grep -v '^#' /etc/cron.d/tava)
  user=\$(echo "\$line" | awk '{print \$6}')
  cmd=\$(echo "\$line" | cut -d' ' -f7- | sed 's/\\\\%/%/g')
  [ "\$user" = tava ] || fail "the cron line runs as \$user"
  sleep 1  # a new second: another backup name
  setpriv --reuid=tava --regid=tava --init-groups -- bash -c "\$cmd" || fail "the cron line's command: \$cmd"
  [ "\$(ls /var/backups/tava/tava-*.db | wc -l)" = 2 ] || fail "the cron line made no backup: \$(ls /var/backups/tava)"
  # An enrolment after the backups: the restore drops it.
  enrol >/dev/null
  [ "\$(participants /var/lib/tava/tava.db)" = 2 ] || fail "the second enrolment is not stored"
  echo "guide_test: checked: the backups in /var/backups/tava, by the guide's command and the cron line's" >&2
}
after_restore() {
  grep -q "tava restore: .* -> /var/lib/tava/tava.db (.*backup ok, restored ok; 1 participants" $W/block-$(printf %02d "$b_restore").txt ||
    fail "restore: \$(cat $W/block-$(printf %02d "$b_restore").txt)"
  [ "\$(stat -c %U:%G /var/lib/tava/tava.db)" = tava:tava ] || fail "the restored database is not the service's"
  [ "\$(curl -s -H "Authorization: Bearer \$(cat /etc/tava/admin-token)" https://study.example.org/api/admin/export/participants.csv | tail -n +2 | wc -l)" = 1 ] ||
    fail "after the restore the server does not list the backup's one participant"
  systemctl stop tava
  echo "guide_test: checked: the restore gave back the backup's one participant, the server serves it" >&2
}
CHECKS

bash "$W/driver.sh" >"$W/driver.txt" 2>&1 || { cat "$W/driver.txt"; fail "docs/deploy.md, followed"; }
grep "^+ block\|^guide_test: checked" "$W/driver.txt"
[ "$(grep -c "^guide_test: checked" "$W/driver.txt")" = 3 ] || fail "the test's own checks did not all run"
echo "guide_test: 1 passed, 0 failed"
