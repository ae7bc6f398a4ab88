# The one harness of the command-line tests (tests/cli, tests/stats): run `tava` once, check its exit code and
# match its output by regex (cli_check.cmake does the run).
#
# tava_cli_check(NAME <name> ARGS <arg>... [RC <code>] [MATCH <regex>...] [STDOUT_NOT <regex>...] [NONFINITE_OK])
#   registers the test cli.<name>. Every MATCH regex must match stdout+stderr; no STDOUT_NOT regex may match
#   stdout. Stdout never holds NaN, inf or a JSON null unless NONFINITE_OK (for `tava stats`, which writes an
#   undefined statistic as null and an infinite one as "inf", as its --help documents). RC defaults to 0.
#   A regex with an unbalanced "[" must be the last argument (CMake lists do not split inside brackets).
set(TAVA_CLI_CHECK ${CMAKE_CURRENT_LIST_DIR}/cli_check.cmake)
function(tava_cli_check)
  cmake_parse_arguments(T "NONFINITE_OK" "NAME;RC" "ARGS;MATCH;STDOUT_NOT" ${ARGN})
  if(NOT DEFINED T_RC)
    set(T_RC 0)
  endif()
  list(JOIN T_ARGS "@@" args)
  list(JOIN T_MATCH "@@" match)
  list(JOIN T_STDOUT_NOT "@@" stdout_not)
  if(T_NONFINITE_OK)
    set(nonfinite_ok 1)
  else()
    set(nonfinite_ok 0)
  endif()
  add_test(NAME cli.${T_NAME}
           COMMAND ${CMAKE_COMMAND} -DTAVA=$<TARGET_FILE:tava> -DARGS=${args} -DEXPECT_RC=${T_RC} -DMATCH=${match}
                   -DSTDOUT_NOT=${stdout_not} -DNONFINITE_OK=${nonfinite_ok} -P ${TAVA_CLI_CHECK})
  set_tests_properties(cli.${T_NAME} PROPERTIES TIMEOUT 60 LABELS cli)
endfunction()
