# tava_report_tests: libs/report's build_report against the files `tava report` wrote before the report moved
# into the library (golden/), its errors, and the server's in-memory path (tables_from_csv).
add_executable(tava_report_tests report_test.cpp)
target_link_libraries(tava_report_tests PRIVATE tava::report GTest::gtest_main tava::warnings)
gtest_discover_tests(tava_report_tests PROPERTIES LABELS unit ENVIRONMENT "TAVA_REPORT_TESTS=${CMAKE_CURRENT_SOURCE_DIR}")
