# fuzz.smoke: scripts/fuzz.sh 10 — builds the libFuzzer targets of fuzz/ in their own clang build folder,
# runs fuzz/regressions/ through them, then fuzzes each target for 10 s. Registered only when clang++ and its
# libFuzzer/ASan runtime (Debian: clang, libclang-rt-14-dev) are installed; the script itself exits 77 (skip)
# when they are not.
find_program(TAVA_CLANGXX NAMES clang++ clang++-14)
if(TAVA_CLANGXX)
  execute_process(COMMAND ${TAVA_CLANGXX} -print-runtime-dir OUTPUT_VARIABLE tava_clang_rt_dir
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(TAVA_CLANGXX AND EXISTS "${tava_clang_rt_dir}/libclang_rt.fuzzer-x86_64.a"
   AND EXISTS "${tava_clang_rt_dir}/libclang_rt.asan-x86_64.a")
  add_test(NAME fuzz.smoke COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh 10)
  set_tests_properties(fuzz.smoke PROPERTIES
    ENVIRONMENT "TAVA_FUZZ_BUILD=${CMAKE_BINARY_DIR}/fuzz-build"
    SKIP_RETURN_CODE 77 TIMEOUT 1500 LABELS fuzz)  # the clang + ASan build of every target is most of it
else()
  message(STATUS "fuzz.smoke not registered: clang++ with libclang-rt (libFuzzer, ASan) not found")
endif()
