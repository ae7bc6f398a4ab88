#!/usr/bin/env bash
# Installs exactly the Debian packages tava needs. Idempotent: does nothing when all are present.
set -euo pipefail

packages=(
  g++ cmake ninja-build make pkg-config
  libgtest-dev libgmock-dev libbenchmark-dev
  libboost-dev          # Boost.Math (digamma, trigamma, lgamma), Boost.Beast/Asio (the server's transport); header-only
  libnlopt-cxx-dev      # bounded optimizer for the trust-parameter fit
  nlohmann-json3-dev    # JSON output and prior files
  libcli11-dev          # command-line parsing
  libtomlplusplus-dev   # study files
  libcpp-httplib-dev    # the load tester's HTTP client (tava loadtest)
  libssl-dev openssl    # tava serve over HTTPS (Boost.Asio SSL over OpenSSL); the tests make their certificates
  libsqlite3-dev        # experiment server: the embedded database (WAL)
  libpqxx-dev           # experiment server: the PostgreSQL store (several tava serve on one database)
  libssl-dev            # experiment server: SHA-256 of agent keys and pilot links (OpenSSL libcrypto)
  postgresql            # PostgreSQL 15 server: .ci/run starts one for the PostgreSQL store and server tests
  clang libclang-rt-14-dev  # fuzz/ (scripts/fuzz.sh, ctest fuzz.smoke): clang 14 with libFuzzer, ASan, UBSan
  chromium              # headless browser of the e2e tests of web/ (driven by playwright-core; never its own download)
  nginx curl            # deploy.nginx: the reverse proxy of docs/deploy/nginx.conf in front of tava serve, on loopback
  # ---- the Python module `tava` (python/, docs/python.md) ----
  pybind11-dev python3-dev python3-numpy  # build: the pybind11 extension; numpy for its tables
  python3-pytest python3-pandas python3-matplotlib  # tests (python.pytest) and examples; pandas, matplotlib optional at run time
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# The browser side (web/): jsPsych and playwright-core from the npm registry, pinned by package-lock.json;
# `npm ci` copies the jsPsych bundles into web/vendor/ (postinstall). Idempotent: skipped when node_modules
# matches the lock file and web/vendor/ is there.
npm_step() {
  local root
  root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  if ! command -v npm >/dev/null 2>&1; then
    echo "install-deps: npm not found; the web testbed and its browser tests need Node.js 20 and npm" >&2
    return 1
  fi
  if [ -f "$root/node_modules/.package-lock.json" ] && [ -f "$root/web/vendor/jspsych.js" ] &&
     cmp -s <(node -e 'const l=require(process.argv[1]);console.log(JSON.stringify(Object.keys(l.packages).filter(k=>k).sort().map(k=>[k,l.packages[k].version])))' "$root/package-lock.json") \
            <(node -e 'const l=require(process.argv[1]);console.log(JSON.stringify(Object.keys(l.packages).filter(k=>k).sort().map(k=>[k,l.packages[k].version])))' "$root/node_modules/.package-lock.json"); then
    echo "install-deps: node_modules up to date"
    return 0
  fi
  echo "install-deps: npm ci (web testbed, e2e tests)"
  (cd "$root" && npm ci --no-audit --no-fund --loglevel=error)
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  npm_step
  exit 0
fi

if ! command -v apt-get >/dev/null 2>&1; then
  echo "install-deps: apt-get not found; tava needs Debian bookworm (or a derivative). Missing: ${missing[*]}" >&2
  exit 1
fi
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO=sudo
  else
    echo "install-deps: not root and no sudo; run as root: apt-get install ${missing[*]}" >&2
    exit 1
  fi
else
  SUDO=
fi

echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
npm_step
