#!/usr/bin/env bash
# The installed libraries as a user of them sees them (tests/install/CMakeLists.txt):
#   tests/install/consumer_test.sh BUILD_DIR SOURCE_DIR CXX
set -euo pipefail
BUILD=$1 SRC=$2 CXX=$3
W=$(mktemp -d /tmp/tava-install.XXXXXX)
trap 'rm -rf "$W"' EXIT
fail() { echo "consumer_test: FAIL: $*" >&2; exit 1; }
# Known answer (model.md §5, κ = 0, one site): Q = (−2.32, −2.08), so the armored robot; trust 3/5.
expected="tava [0-9.]+: recommendation 1, Q = \(-2\.3200, -2\.0800\), trust 0\.6000"

cmake --install "$BUILD" --prefix "$W/prefix" --component development >"$W/install.log"
for f in include/tava/core/queries.hpp include/tava/core/version.hpp include/tava/sim/study_runner.hpp; do
  [ -f "$W/prefix/$f" ] || fail "not installed: $f"
done
config=$(find "$W/prefix" -name tavaConfig.cmake)
[ -n "$config" ] && [ -f "$(dirname "$config")/tavaConfigVersion.cmake" ] || fail "no tavaConfig.cmake with its version file"
# The exported libraries need none of the server's dependencies.
if grep -Eiq "pqxx|sqlite|httplib|openssl|cli11|pybind" "$(dirname "$config")"/tavaTargets*.cmake; then
  fail "the exported targets name a server dependency: $(grep -Eio 'pqxx|sqlite|httplib|openssl|cli11|pybind' "$(dirname "$config")"/tavaTargets*.cmake | sort -u)"
fi

# 1. CMake: find_package(tava REQUIRED COMPONENTS core).
cmake -S "$SRC/examples/cpp-consumer" -B "$W/cmake-build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$CXX" -DCMAKE_PREFIX_PATH="$W/prefix" >"$W/configure.log" 2>&1 || { cat "$W/configure.log"; fail "configure"; }
cmake --build "$W/cmake-build" >"$W/build.log" 2>&1 || { cat "$W/build.log"; fail "build"; }
out=$("$W/cmake-build/tava_consumer")
[[ $out =~ ^$expected$ ]] || fail "find_package consumer printed: $out"
echo "consumer_test: find_package(tava COMPONENTS core): $out"

# An unknown component and a version from the future are refused by find_package.
mkdir -p "$W/bad"
printf 'cmake_minimum_required(VERSION 3.25)\nproject(bad LANGUAGES CXX)\nfind_package(tava REQUIRED COMPONENTS %s)\n' \
  server >"$W/bad/CMakeLists.txt"
if cmake -S "$W/bad" -B "$W/bad/b" -DCMAKE_PREFIX_PATH="$W/prefix" >"$W/bad.log" 2>&1; then fail "COMPONENTS server accepted"; fi
grep -q "tava has no component 'server'" "$W/bad.log" || { cat "$W/bad.log"; fail "no message naming the component"; }
printf 'cmake_minimum_required(VERSION 3.25)\nproject(bad LANGUAGES CXX)\nfind_package(tava 9.0 REQUIRED)\n' >"$W/bad/CMakeLists.txt"
if cmake -S "$W/bad" -B "$W/bad/c" -DCMAKE_PREFIX_PATH="$W/prefix" >"$W/bad.log" 2>&1; then fail "version 9.0 accepted"; fi

# 2. pkg-config tava (relocatable: found from its own folder).
pc=$(dirname "$(find "$W/prefix" -name tava.pc)")
flags=$(PKG_CONFIG_PATH=$pc pkg-config --cflags --libs tava)
# shellcheck disable=SC2086
"$CXX" -O1 -o "$W/pc-consumer" "$SRC/examples/cpp-consumer/main.cpp" $flags || fail "g++ \$(pkg-config --cflags --libs tava)"
out=$("$W/pc-consumer")
[[ $out =~ ^$expected$ ]] || fail "pkg-config consumer printed: $out"
echo "consumer_test: pkg-config tava: $out"
echo "consumer_test: 1 passed, 0 failed"
