#!/usr/bin/env bash
# Installs exactly the Debian packages tava needs, by group, and the npm packages of the web testbed:
#
#   scripts/install-deps.sh [run] [build] [test] [all]      (no argument: all)
#
#   run    what `tava serve` needs at run time beyond the binary: Node.js + npm for the web testbed's
#          packages (npm ci → web/vendor/), OpenSSL's command line for certificates
#   build  compiler, CMake, Ninja and the libraries (with GoogleTest and Google Benchmark: the default build
#          builds the tests and benchmarks too)
#   test   what the tests need beyond the build: PostgreSQL server, clang for the fuzzers, clang-format (the
#          format check), Chromium (browser tests), nginx and curl (deploy test), the Python test packages
#
# `make run` installs run + build, `make test` all. Idempotent and quick when everything is present (it runs on
# every make). As root it calls apt-get directly (no sudo needed); otherwise through sudo when there is one.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

run_packages=(
  openssl               # tava serve over HTTPS: certificates (the tests make theirs with it)
)
build_packages=(
  g++ cmake ninja-build make pkg-config
  libgtest-dev libgmock-dev libbenchmark-dev
  libboost-dev          # Boost.Math (digamma, trigamma, lgamma), Boost.Beast/Asio (the server's transport); header-only
  libnlopt-cxx-dev      # bounded optimizer for the trust-parameter fit
  nlohmann-json3-dev    # JSON output and prior files
  libcli11-dev          # command-line parsing
  libtomlplusplus-dev   # study files
  libcpp-httplib-dev    # the load tester's HTTP client (tava loadtest)
  libssl-dev            # tava serve over HTTPS (Boost.Asio SSL over OpenSSL); SHA-256 of agent keys and pilot links
  libsqlite3-dev        # experiment server: the embedded database (WAL)
  libpqxx-dev           # experiment server: the PostgreSQL store (several tava serve on one database)
  libsodium-dev         # admin accounts: passwords as Argon2id (crypto_pwhash); the .deb depends on libsodium23 (shlibdeps)
  libzip-dev            # the study package (GET /api/admin/export/package.zip); the .deb depends on libzip4 (shlibdeps)
  pybind11-dev python3-dev python3-numpy  # the Python bindings
  python3-pip python3-setuptools python3-wheel python3-venv  # pip install . --no-build-isolation (pyproject.toml)
  dpkg-dev file         # cpack -G DEB: dpkg-shlibdeps computes the package's dependencies
)
test_packages=(
  postgresql            # PostgreSQL 15 server: .ci/run starts one for the PostgreSQL store and server tests
  clang libclang-rt-14-dev  # fuzz/ (scripts/fuzz.sh, ctest fuzz.smoke): clang 14 with libFuzzer, ASan, UBSan
  clang-format-14       # scripts/format.sh --check (.ci/run): one clang-format version, so one formatting
  chromium              # headless browser of the e2e tests of web/ (driven by playwright-core; never its own download)
  nginx curl            # deploy.nginx: the reverse proxy of docs/deploy/nginx.conf in front of tava serve, on loopback
  python3-pytest python3-pandas python3-matplotlib  # tests of the Python bindings
  python3-distributed   # tests/python: tava.simulate and the sweep's shares under dask.distributed
  slurm-wlm munge       # tests/cli/slurm_test.sh: tava sweep --slurm on a single-node Slurm of its own
)

want_run=0 want_build=0 want_test=0
[ $# -eq 0 ] && set -- all
for group in "$@"; do
  case "$group" in
    run) want_run=1 ;;
    build) want_build=1 ;;
    test) want_test=1 ;;
    all) want_run=1 want_build=1 want_test=1 ;;
    *) echo "install-deps: unknown group '$group' (run, build, test or all)" >&2; exit 2 ;;
  esac
done

packages=()
[ "$want_run" -eq 1 ] && packages+=("${run_packages[@]}")
[ "$want_build" -eq 1 ] && packages+=("${build_packages[@]}")
[ "$want_test" -eq 1 ] && packages+=("${test_packages[@]}")
# Node.js and npm (web testbed, browser tests): Debian's unless a node with npm is already there (NodeSource's
# nodejs bundles npm and conflicts with Debian's npm package).
needs_node=$(( want_run || want_test ))
if [ "$needs_node" -eq 1 ] && ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

# One dpkg-query for all of them (it runs on every make).
declare -A installed=()
while read -r name status; do
  [ "$status" = "install ok installed" ] && installed[$name]=1
done < <(dpkg-query -W -f='${Package} ${Status}\n' "${packages[@]}" 2>/dev/null || true)
missing=()
for p in "${packages[@]}"; do
  [ -n "${installed[$p]:-}" ] || missing+=("$p")
done

# The browser side (web/): jsPsych and playwright-core from the npm registry, pinned by package-lock.json;
# `npm ci` copies the jsPsych bundles into web/vendor/ (postinstall). Idempotent: skipped when node_modules
# matches the lock file and web/vendor/ is there.
npm_step() {
  if ! command -v npm >/dev/null 2>&1; then
    echo "install-deps: npm not found; the web testbed and its browser tests need Node.js and npm" >&2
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
finish() {
  if [ "$needs_node" -eq 1 ]; then npm_step; fi
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present ($*)"
  finish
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
finish
