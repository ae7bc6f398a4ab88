cmake_minimum_required(VERSION 3.25)
project(tava VERSION 0.1.0 LANGUAGES CXX)

# Build habits (CMakePresets.json): `release` (what `make` builds), `dev` (ASan + UBSan), `ci` (-Werror).
set(CMAKE_EXPORT_COMPILE_COMMANDS ON CACHE BOOL "Write compile_commands.json (clangd, clang-tidy)")
option(TAVA_WERROR "Treat the warnings of tava::warnings as errors (the ci preset)" OFF)
option(TAVA_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer; a finding aborts (dev)" OFF)

# Warnings live on a private INTERFACE target, never as global flags.
add_library(tava_warnings INTERFACE)
target_compile_options(tava_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                               -Wno-sign-conversion $<$<BOOL:${TAVA_WERROR}>:-Werror>)
add_library(tava::warnings ALIAS tava_warnings)

# Sanitizers are global (every library, test and program of the build), unlike the warnings: instrumenting
# only some code misses the bugs at the boundaries. -fno-sanitize-recover: UBSan aborts on its first finding too.
if(TAVA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# What is built, each part with its own dependencies only (docs/architecture.md, Building parts): the libraries
# core, stats, study, sim and report always (Boost, NLopt, nlohmann_json, toml++); TAVA_SERVER the store, server,
# load tester and the `tava` program (SQLite, OpenSSL, cpp-httplib, CLI11); TAVA_POSTGRES its PostgreSQL
# backend (libpqxx); TAVA_PYTHON the Python module (pybind11, Python headers).
option(TAVA_SERVER "Build the store, the server, the load tester and the tava program" ON)
option(TAVA_POSTGRES "Build the store's PostgreSQL backend (libpqxx; needs TAVA_SERVER)" ON)
option(TAVA_PYTHON "Build the Python module tava (pybind11)" ON)
option(TAVA_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(TAVA_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(TAVA_FUZZ "Build the libFuzzer targets of fuzz/ (clang; sanitizers on those targets only)" OFF)
if(TAVA_POSTGRES AND NOT TAVA_SERVER)
  set(TAVA_POSTGRES OFF)
endif()

add_subdirectory(libs/core)
add_subdirectory(libs/stats)
add_subdirectory(libs/study)
add_subdirectory(libs/sim)
add_subdirectory(libs/report)
if(TAVA_SERVER)
  add_subdirectory(libs/protocol)
  add_subdirectory(libs/store)
  add_subdirectory(libs/server)
  add_subdirectory(libs/loadtest)
  add_subdirectory(apps/tava)
endif()
if(TAVA_PYTHON)
  add_subdirectory(python)  # the Python module `tava` (docs/python.md)
endif()
if(TAVA_FUZZ)
  add_subdirectory(fuzz)
endif()

if(TAVA_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TAVA_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# cmake --install: the libraries as the CMake package `tava` (find_package(tava COMPONENTS core …)) and tava.pc,
# the program, the web pages and the service files (cmake/install.cmake); cpack -G DEB: the Debian packages
# tava and tava-dev (packaging/).
include(cmake/install.cmake)
include(packaging/cpack.cmake)
