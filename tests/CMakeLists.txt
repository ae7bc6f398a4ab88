find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per library (fast links); CLI integration tests check output by regex. What they share
# is in support/: the temporary folder, the test database, the Latin-square rule, the CLI harness (cli.cmake).
add_subdirectory(support)
include(support/cli.cmake)
add_subdirectory(core)
add_subdirectory(study)
add_subdirectory(sim)
add_subdirectory(cli)
add_subdirectory(python)  # python.pytest: the Python module
add_subdirectory(stats)
add_subdirectory(report)
add_subdirectory(store)
add_subdirectory(server)
add_subdirectory(e2e)
add_subdirectory(deploy)  # deploy.nginx: tests/deploy/nginx_test.sh
add_subdirectory(fuzz)  # fuzz.smoke: scripts/fuzz.sh 10 (needs clang; skipped without it)
