# Unit tests of libs/store: the TrialStore contract on SQLite (temporary files) and on PostgreSQL (a schema per
# test in $TAVA_TEST_POSTGRES_URL; skipped when unset). One GoogleTest executable.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET libpqxx)
add_executable(tava_store_tests store_test.cpp read_only_test.cpp)
target_include_directories(tava_store_tests PRIVATE ${PROJECT_SOURCE_DIR}/libs/store/src)  # migrations.hpp
target_link_libraries(tava_store_tests PRIVATE tava::store GTest::gtest_main PkgConfig::SQLITE3 PkgConfig::PQXX
                                               tava::warnings)
target_link_libraries(tava_store_tests PRIVATE tava::test_support)  # tests/support
gtest_discover_tests(tava_store_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS unit)

# Several `tava serve` processes on one PostgreSQL database, through real HTTP (skipped, exit 77, without
# TAVA_TEST_POSTGRES_URL): a round-robin participant and concurrent enrolments keep the Latin square balanced.
find_program(TAVA_NODE node)
find_program(TAVA_PSQL psql)
if(TAVA_NODE AND TAVA_PSQL)
  add_test(NAME store.postgres_multiprocess COMMAND ${TAVA_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess.mjs)
  set_tests_properties(store.postgres_multiprocess PROPERTIES
    ENVIRONMENT "TAVA_BIN=$<TARGET_FILE:tava>"
    SKIP_RETURN_CODE 77
    TIMEOUT 180)
else()
  message(WARNING "store: node or psql not found; store.postgres_multiprocess is not registered")
endif()
