find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
if(TAVA_POSTGRES)
  pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET libpqxx)  # Debian libpqxx-dev (6.4 in bookworm)
endif()

# The numbered migrations, applied in order at open (add new files at the end of these lists). Every number has
# one file per dialect: sql/NNN_*.sql (SQLite) and sql/postgres/NNN_*.sql (PostgreSQL).
set(tava_store_migrations ${CMAKE_CURRENT_SOURCE_DIR}/sql/001_initial.sql
                          ${CMAKE_CURRENT_SOURCE_DIR}/sql/002_cluster_by_participant.sql
                          ${CMAKE_CURRENT_SOURCE_DIR}/sql/003_credentials.sql
                          ${CMAKE_CURRENT_SOURCE_DIR}/sql/004_events.sql
                          ${CMAKE_CURRENT_SOURCE_DIR}/sql/005_item_position.sql
                          ${CMAKE_CURRENT_SOURCE_DIR}/sql/006_preference_weights.sql
                          ${CMAKE_CURRENT_SOURCE_DIR}/sql/007_integrity.sql
                          ${CMAKE_CURRENT_SOURCE_DIR}/sql/008_studies.sql
                          ${CMAKE_CURRENT_SOURCE_DIR}/sql/009_timeouts_sources.sql
                          ${CMAKE_CURRENT_SOURCE_DIR}/sql/010_accounts.sql)
set(tava_store_postgres_migrations ${CMAKE_CURRENT_SOURCE_DIR}/sql/postgres/001_initial.sql
                                   ${CMAKE_CURRENT_SOURCE_DIR}/sql/postgres/002_cluster_by_participant.sql
                                   ${CMAKE_CURRENT_SOURCE_DIR}/sql/postgres/003_credentials.sql
                                   ${CMAKE_CURRENT_SOURCE_DIR}/sql/postgres/004_events.sql
                                   ${CMAKE_CURRENT_SOURCE_DIR}/sql/postgres/005_item_position.sql
                                   ${CMAKE_CURRENT_SOURCE_DIR}/sql/postgres/006_preference_weights.sql
                                   ${CMAKE_CURRENT_SOURCE_DIR}/sql/postgres/007_integrity.sql
                                   ${CMAKE_CURRENT_SOURCE_DIR}/sql/postgres/008_studies.sql
                                   ${CMAKE_CURRENT_SOURCE_DIR}/sql/postgres/009_timeouts_sources.sql
                                   ${CMAKE_CURRENT_SOURCE_DIR}/sql/postgres/010_accounts.sql)

# tava_store_embed(<out.cpp> <function> <files>...): the migrations compiled into the binary.
function(tava_store_embed out func)
  list(JOIN ARGN "\;" files)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DOUT=${out} "-DFILES=${files}" -DFUNC=${func}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_sql.cmake
    DEPENDS ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/embed_sql.cmake
    COMMENT "Embedding the SQL migrations (${func})")
endfunction()
set(tava_store_embedded ${CMAKE_CURRENT_BINARY_DIR}/migrations.cpp)
set(tava_store_postgres_embedded ${CMAKE_CURRENT_BINARY_DIR}/postgres_migrations.cpp)
tava_store_embed(${tava_store_embedded} migrations ${tava_store_migrations})
tava_store_embed(${tava_store_postgres_embedded} postgres_migrations ${tava_store_postgres_migrations})

add_library(tava_store
  src/sqlite_store.cpp
  src/open_store.cpp
  src/backup.cpp
  ${tava_store_embedded}
)
add_library(tava::store ALIAS tava_store)
target_include_directories(tava_store PUBLIC include PRIVATE src)
target_link_libraries(tava_store PUBLIC tava::core PRIVATE tava::warnings PkgConfig::SQLITE3)
if(TAVA_POSTGRES)  # without it, a postgresql:// --db is refused with a message naming the option
  target_sources(tava_store PRIVATE src/postgres_store.cpp ${tava_store_postgres_embedded})
  target_compile_definitions(tava_store PRIVATE TAVA_WITH_POSTGRES)
  target_link_libraries(tava_store PRIVATE PkgConfig::PQXX)
endif()
