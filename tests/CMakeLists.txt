find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per library (fast links); CLI integration tests check output by regex. What they share
# is in support/: the temporary folder, the test database, the Latin-square rule, the CLI harness (cli.cmake).
# Without TAVA_SERVER only the libraries' unit tests that need no `tava` program (core, study, sim); the store
# and server tests need TAVA_POSTGRES (their test database runs on both backends).
add_subdirectory(support)
include(support/cli.cmake)
add_subdirectory(core)
add_subdirectory(study)
add_subdirectory(sim)
if(TAVA_SERVER)
  add_subdirectory(cli)
  if(TAVA_PYTHON)
    add_subdirectory(python)  # python.pytest: the Python module
  endif()
  add_subdirectory(stats)
  add_subdirectory(report)
  if(TAVA_POSTGRES)
    add_subdirectory(store)
    add_subdirectory(server)
  endif()
  add_subdirectory(e2e)
  add_subdirectory(package)  # package.publish, cli.codebook.docs: datapackage.json validated, docs/data.md
  add_subdirectory(deploy)  # deploy.nginx (tests/deploy/nginx_test.sh), deploy.guide, deploy.restore
  add_subdirectory(install)  # install.cpp-consumer, install.pkg-config, install.python-venv
  add_subdirectory(fuzz)  # fuzz.smoke: scripts/fuzz.sh 10 (needs clang; skipped without it)
endif()
