# libFuzzer targets for tava's input decoders (fuzz/README.md). Configured only with -DTAVA_FUZZ=ON and clang:
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTAVA_FUZZ=ON
#
# Sanitizers are never global flags: the library sources a target needs are compiled a second time here, into
# static libraries tava_fuzz_<lib>, with the flags of the INTERFACE target tava_fuzz_sanitize
# (AddressSanitizer, UndefinedBehaviorSanitizer with every check fatal, libFuzzer coverage). The normal
# libraries (tava_core, tava_study, ...) of the same build tree stay uninstrumented.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TAVA_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

find_package(Boost 1.74 REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
pkg_check_modules(TAVA_FUZZ_NLOPT REQUIRED IMPORTED_TARGET nlopt)

add_library(tava_fuzz_sanitize INTERFACE)
target_compile_options(tava_fuzz_sanitize INTERFACE -fsanitize=address,undefined -fsanitize=fuzzer-no-link
                                                     -fno-sanitize-recover=all -fno-omit-frame-pointer)
target_link_options(tava_fuzz_sanitize INTERFACE -fsanitize=address,undefined)

# The sources of a project library, as absolute paths, read from the library target itself (so a source added
# there is fuzzed too); generated sources (absolute paths in the build tree) are left out: see below.
function(tava_fuzz_sources out lib)
  get_target_property(sources ${lib} SOURCES)
  get_target_property(dir ${lib} SOURCE_DIR)
  set(result "")
  foreach(s IN LISTS sources)
    if(IS_ABSOLUTE "${s}")
      continue()
    endif()
    list(APPEND result "${dir}/${s}")
  endforeach()
  set(${out} ${result} PARENT_SCOPE)
endfunction()

# libs/core
tava_fuzz_sources(core_sources tava_core)
add_library(tava_fuzz_core STATIC ${core_sources})
target_include_directories(tava_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR}/libs/core/include ${PROJECT_BINARY_DIR}/libs/core/include)
target_compile_features(tava_fuzz_core PUBLIC cxx_std_20)
target_link_libraries(tava_fuzz_core PUBLIC tava_fuzz_sanitize PRIVATE Boost::headers PkgConfig::TAVA_FUZZ_NLOPT)

# libs/stats
tava_fuzz_sources(stats_sources tava_stats)
add_library(tava_fuzz_stats STATIC ${stats_sources})
target_include_directories(tava_fuzz_stats PUBLIC ${PROJECT_SOURCE_DIR}/libs/stats/include)
target_compile_features(tava_fuzz_stats PUBLIC cxx_std_20)
target_link_libraries(tava_fuzz_stats PUBLIC tava_fuzz_sanitize tava_fuzz_core PRIVATE Boost::headers)

# libs/study. The population data are embedded by the same script as libs/study/CMakeLists.txt does (a custom
# command's output is built only for targets of its own directory).
# toml++: by default the Debian shared library, as tava links it (its parser is then not instrumented).
# TAVA_FUZZ_TOML_HEADER_ONLY=ON compiles it header-only into the target instead (the same 3.3.0 headers), so
# the sanitizers and the coverage reach the TOML parser too; that finds a known toml++ 3.3.0 bug within
# seconds (fuzz/README.md), which is why it is not the default.
option(TAVA_FUZZ_TOML_HEADER_ONLY "fuzz/: instrument toml++ (header-only) instead of linking the shared library" OFF)
pkg_check_modules(TAVA_FUZZ_TOML REQUIRED IMPORTED_TARGET tomlplusplus)
set(tava_fuzz_data_dir ${PROJECT_SOURCE_DIR}/data/bhat2022-trust-params)
set(tava_fuzz_embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_data.cpp)
add_custom_command(
  OUTPUT ${tava_fuzz_embedded}
  COMMAND ${CMAKE_COMMAND} -DOUT=${tava_fuzz_embedded}
          "-DFILES=bdm.json=${tava_fuzz_data_dir}/bdm.json\;disbeliever.json=${tava_fuzz_data_dir}/disbeliever.json\;oscillator.json=${tava_fuzz_data_dir}/oscillator.json"
          -P ${PROJECT_SOURCE_DIR}/libs/study/embedded_data.cmake
  DEPENDS ${tava_fuzz_data_dir}/bdm.json ${tava_fuzz_data_dir}/disbeliever.json
          ${tava_fuzz_data_dir}/oscillator.json ${PROJECT_SOURCE_DIR}/libs/study/embedded_data.cmake
  COMMENT "Embedding the population data (fuzz build)")
tava_fuzz_sources(study_sources tava_study)
add_library(tava_fuzz_study STATIC ${study_sources} ${tava_fuzz_embedded})
target_include_directories(tava_fuzz_study PUBLIC ${PROJECT_SOURCE_DIR}/libs/study/include
                                           PRIVATE ${PROJECT_SOURCE_DIR}/libs/study/src)
target_link_libraries(tava_fuzz_study PUBLIC tava_fuzz_core nlohmann_json::nlohmann_json PRIVATE tava_fuzz_stats)
if(TAVA_FUZZ_TOML_HEADER_ONLY)
  target_compile_definitions(tava_fuzz_study PRIVATE TOML_HEADER_ONLY=1)
else()
  target_link_libraries(tava_fuzz_study PRIVATE PkgConfig::TAVA_FUZZ_TOML)
endif()

# apps/tava/cli.cpp: the CLI's strict value parsers.
add_library(tava_fuzz_cli STATIC ${PROJECT_SOURCE_DIR}/apps/tava/cli.cpp)
# cli.hpp includes headers of libs/sim (only declarations of it are used, so its sources are not built).
target_include_directories(tava_fuzz_cli PUBLIC ${PROJECT_SOURCE_DIR}/apps/tava ${PROJECT_SOURCE_DIR}/libs/sim/include)
target_link_libraries(tava_fuzz_cli PUBLIC tava_fuzz_study tava_fuzz_stats CLI11::CLI11)

# One executable per decoder: fuzz_<name>, harness <name>.cpp, seeds corpus/<name>/, reproducers
# regressions/<name>/, optional dictionary dict/<name>.dict.
function(tava_fuzz_target name)
  add_executable(fuzz_${name} ${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endfunction()

tava_fuzz_target(study tava_fuzz_study)
tava_fuzz_target(csv tava_fuzz_stats)
tava_fuzz_target(prior tava_fuzz_study)
tava_fuzz_target(cli_number tava_fuzz_cli)

add_custom_target(fuzz_all DEPENDS fuzz_study fuzz_csv fuzz_prior fuzz_cli_number)

# libs/server's api layer (request decoding) over the real service and an in-memory SQLite store.
option(TAVA_FUZZ_SERVER "fuzz/: also build fuzz_server_api" ON)
if(TAVA_FUZZ_SERVER)
  find_package(Threads REQUIRED)
  pkg_check_modules(TAVA_FUZZ_SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
  # The SQLite store only (the harness opens it with open_sqlite_store), with every migration of libs/store/sql
  # embedded by libs/store's script, in the order of their numbers (the names sort by them).
  file(GLOB tava_fuzz_migrations CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/libs/store/sql/[0-9][0-9][0-9]_*.sql)
  list(SORT tava_fuzz_migrations)
  set(tava_fuzz_migrations_cpp ${CMAKE_CURRENT_BINARY_DIR}/migrations.cpp)
  list(JOIN tava_fuzz_migrations "\;" tava_fuzz_migration_list)
  add_custom_command(
    OUTPUT ${tava_fuzz_migrations_cpp}
    COMMAND ${CMAKE_COMMAND} -DOUT=${tava_fuzz_migrations_cpp} "-DFILES=${tava_fuzz_migration_list}" -DFUNC=migrations
            -P ${PROJECT_SOURCE_DIR}/libs/store/embed_sql.cmake
    DEPENDS ${tava_fuzz_migrations} ${PROJECT_SOURCE_DIR}/libs/store/embed_sql.cmake
    COMMENT "Embedding the SQL migrations (fuzz build)")
  add_library(tava_fuzz_store STATIC ${PROJECT_SOURCE_DIR}/libs/store/src/sqlite_store.cpp ${tava_fuzz_migrations_cpp})
  target_include_directories(tava_fuzz_store PUBLIC ${PROJECT_SOURCE_DIR}/libs/store/include
                                             PRIVATE ${PROJECT_SOURCE_DIR}/libs/store/src)
  target_link_libraries(tava_fuzz_store PUBLIC tava_fuzz_core PRIVATE PkgConfig::TAVA_FUZZ_SQLITE3)
  # libs/server's sources but http_server.cpp (the Beast transport): it is not part of request decoding.
  find_package(OpenSSL REQUIRED COMPONENTS Crypto)
  # libs/report: the service's /api/admin/report.
  tava_fuzz_sources(report_sources tava_report)
  add_library(tava_fuzz_report STATIC ${report_sources})
  target_include_directories(tava_fuzz_report PUBLIC ${PROJECT_SOURCE_DIR}/libs/report/include)
  target_link_libraries(tava_fuzz_report PUBLIC tava_fuzz_stats tava_fuzz_study nlohmann_json::nlohmann_json)
  tava_fuzz_sources(server_sources tava_server)
  list(FILTER server_sources EXCLUDE REGEX "/http_server\\.cpp$")
  add_library(tava_fuzz_server STATIC ${server_sources})
  pkg_check_modules(TAVA_FUZZ_LIBZIP REQUIRED IMPORTED_TARGET libzip)
  pkg_check_modules(TAVA_FUZZ_SODIUM REQUIRED IMPORTED_TARGET libsodium)  # accounts.cpp: Argon2id
  target_include_directories(tava_fuzz_server PUBLIC ${PROJECT_SOURCE_DIR}/libs/server/include
                                                     ${PROJECT_SOURCE_DIR}/libs/protocol/include)
  target_link_libraries(tava_fuzz_server PUBLIC tava_fuzz_study tava_fuzz_store tava_fuzz_report Threads::Threads OpenSSL::Crypto
                                                PkgConfig::TAVA_FUZZ_LIBZIP PkgConfig::TAVA_FUZZ_SODIUM)
  tava_fuzz_target(server_api tava_fuzz_server)
  add_dependencies(fuzz_all fuzz_server_api)
endif()
