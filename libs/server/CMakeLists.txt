find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# transport (http_server.cpp, the only file that includes httplib) → api → service.
add_library(tava_server
  src/service.cpp
  src/api.cpp
  src/http_server.cpp
)
add_library(tava::server ALIAS tava_server)
target_include_directories(tava_server PUBLIC include)
target_link_libraries(tava_server PUBLIC tava::core tava::study tava::store Threads::Threads
                                  PRIVATE tava::warnings PkgConfig::HTTPLIB)

# What keeps strangers from abusing a study (protect.cpp): agent keys and pilot links are stored as SHA-256
# (OpenSSL libcrypto, Debian libssl-dev), the enrolment rate limit, recruitment ids, the fast-answer flag.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_sources(tava_server PRIVATE src/protect.cpp)
target_link_libraries(tava_server PRIVATE OpenSSL::Crypto)

# The load generator of `tava loadtest` (and of the reliability tests): simulated participants (libs/sim)
# through the real HTTP API. http_client.cpp is its transport (the other file that includes httplib); the
# read-only database check opens the SQLite file directly.
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
add_library(tava_loadtest
  src/http_client.cpp
  src/loadtest.cpp
)
add_library(tava::loadtest ALIAS tava_loadtest)
target_include_directories(tava_loadtest PUBLIC include)
target_link_libraries(tava_loadtest PUBLIC tava::core tava::study tava::sim Threads::Threads
                                    PRIVATE tava::warnings PkgConfig::HTTPLIB PkgConfig::SQLITE3)
