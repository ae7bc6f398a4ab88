cmake_minimum_required(VERSION 3.25)
project(tava VERSION 0.1.0 LANGUAGES CXX)

# Warnings live on a private INTERFACE target, never as global flags.
add_library(tava_warnings INTERFACE)
target_compile_options(tava_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                               -Wno-sign-conversion)
add_library(tava::warnings ALIAS tava_warnings)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TAVA_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(TAVA_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(TAVA_FUZZ "Build the libFuzzer targets of fuzz/ (clang; sanitizers on those targets only)" OFF)

add_subdirectory(libs/core)
add_subdirectory(libs/stats)
add_subdirectory(libs/study)
add_subdirectory(libs/sim)
add_subdirectory(libs/report)
add_subdirectory(libs/store)
add_subdirectory(libs/server)
add_subdirectory(libs/loadtest)
add_subdirectory(apps/tava)
add_subdirectory(python)  # the Python module `tava` (docs/python.md)
if(TAVA_FUZZ)
  add_subdirectory(fuzz)
endif()

if(TAVA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TAVA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
