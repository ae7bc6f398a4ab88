# The load generator of `tava loadtest` (and of the reliability tests): simulated participants (libs/sim) through
# the real HTTP API of a running server — a client of it, not part of it: of libs/server it uses only the
# protocol (header only). http_client.cpp is its transport (cpp-httplib's client, the only file that includes
# it); the stored rows are checked through a TrialStore opened read-only (libs/store: SQLite or PostgreSQL).
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(tava_loadtest
  src/http_client.cpp
  src/loadtest.cpp
)
add_library(tava::loadtest ALIAS tava_loadtest)
target_include_directories(tava_loadtest PUBLIC include)
target_link_libraries(tava_loadtest PUBLIC tava::core tava::study tava::sim tava::protocol Threads::Threads
                                    PRIVATE tava::store tava::warnings PkgConfig::HTTPLIB)
