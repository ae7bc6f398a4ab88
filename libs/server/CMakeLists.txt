find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)  # Beast + Asio (header-only): the server's transport
find_package(OpenSSL REQUIRED)     # its TLS (tava serve --tls-cert/--tls-key)

# transport (http_server.cpp, the only file that includes Beast/Asio) → api → service, whose units are the
# participant flow (participants, with token_index), admin (lists, exports, report), agents, credentials and
# the event hub.
add_library(tava_server
  src/service.cpp
  src/encode.cpp
  src/participants.cpp
  src/questionnaires.cpp
  src/token_index.cpp
  src/admin.cpp
  src/agents.cpp
  src/credentials.cpp
  src/accounts.cpp
  src/event_hub.cpp
  src/events_log.cpp
  src/api.cpp
  src/http_server.cpp
  src/access_log.cpp
  src/event_stream.cpp
  src/proxy.cpp
  src/web_files.cpp
  src/connection_limits.cpp
)
add_library(tava::server ALIAS tava_server)
target_include_directories(tava_server PUBLIC include PRIVATE src)
target_link_libraries(tava_server PUBLIC tava::core tava::protocol tava::study tava::store tava::report Threads::Threads
                                  PRIVATE tava::warnings Boost::headers OpenSSL::SSL OpenSSL::Crypto)
# One Asio implementation for the library (no deprecated interfaces).
target_compile_definitions(tava_server PRIVATE BOOST_ASIO_NO_DEPRECATED BOOST_BEAST_USE_STD_STRING_VIEW)

# What keeps strangers from abusing a study (protect.cpp): agent keys and pilot links are stored as SHA-256
# (OpenSSL libcrypto, Debian libssl-dev), the enrolment rate limit, recruitment ids, the fast-answer flag.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_sources(tava_server PRIVATE src/protect.cpp)
target_link_libraries(tava_server PRIVATE OpenSSL::Crypto)

# Admin accounts (accounts.cpp): passwords as Argon2id through libsodium (Debian libsodium-dev).
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
target_link_libraries(tava_server PRIVATE PkgConfig::SODIUM)

# The study package (package.cpp): one zip of the exports, by libzip (Debian libzip-dev); run.json names the
# commit the build was configured from.
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
target_sources(tava_server PRIVATE src/package.cpp src/admin_package.cpp)
target_link_libraries(tava_server PRIVATE PkgConfig::LIBZIP)
find_package(Git QUIET)
set(tava_commit unknown)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE tava_commit_out RESULT_VARIABLE tava_commit_rc OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
  if(tava_commit_rc EQUAL 0)
    set(tava_commit ${tava_commit_out})
  endif()
endif()
set_source_files_properties(src/package.cpp PROPERTIES COMPILE_DEFINITIONS "TAVA_COMMIT=\"${tava_commit}\"")
