# API tests of libs/server: the real server on loopback (port 0) with a temporary database, real HTTP through
# httplib's client; every API test on SQLite, and on PostgreSQL when TAVA_TEST_POSTGRES_URL is set; security and
# reliability tests (SQLite); abuse tests (agent keys, enrolment limits, pilot links, the fast flag) on both.
# One GoogleTest executable; its main() is also the server child of the crash test.
find_package(PkgConfig REQUIRED)
find_package(OpenSSL REQUIRED)  # hardening_test.cpp: TLS clients that offer chosen cipher suites
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET libpqxx)
add_executable(tava_server_tests main.cpp api_test.cpp protocol_test.cpp security_test.cpp reliability_test.cpp abuse_test.cpp
                                 transport_test.cpp backup_test.cpp encode_test.cpp loadtest_check_test.cpp siphash_test.cpp world_test.cpp
                                 events_test.cpp questionnaires_test.cpp task_test.cpp hardening_test.cpp integrity_test.cpp
                                 accounts_test.cpp
                                 studies_test.cpp
                                 timeouts_test.cpp)
target_link_libraries(tava_server_tests PRIVATE tava::server tava::loadtest tava::store tava::study GTest::gtest
                                                PkgConfig::HTTPLIB PkgConfig::SQLITE3 PkgConfig::PQXX tava::warnings
                                                tava::stats OpenSSL::SSL)
target_compile_definitions(tava_server_tests PRIVATE TAVA_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples/studies")
# package_test.cpp: GET package.zip streamed and one build at a time; the package of a read-only database.
target_sources(tava_server_tests PRIVATE package_test.cpp)
target_link_libraries(tava_server_tests PRIVATE tava::test_support)  # tests/support: temp_dir.hpp, test_database.hpp
gtest_discover_tests(tava_server_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS unit)
