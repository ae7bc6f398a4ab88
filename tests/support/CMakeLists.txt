# What the test executables share: the temporary folder (temp_dir.hpp), the test database on either store
# backend (test_database.hpp, libpqxx), the Latin-square row rule (latin_square.hpp), a raw loopback connection from
# a chosen source address (raw_connection.hpp). Header only.
add_library(tava_test_support INTERFACE)
target_include_directories(tava_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
add_library(tava::test_support ALIAS tava_test_support)
