find_package(CLI11 REQUIRED)

add_executable(tava
  main.cpp
  cli.cpp
  cmd_demo.cpp
  cmd_model.cpp
  cmd_report.cpp
  cmd_stats.cpp
  cmd_power.cpp
  cmd_calibrate.cpp
  cmd_prior.cpp
  cmd_simulate.cpp
  cmd_sweep.cpp
  cmd_serve.cpp
  cmd_migrate.cpp
  cmd_backup.cpp
  cmd_restore.cpp
  cmd_accounts.cpp
  cmd_loadtest.cpp
  cmd_codebook.cpp
  cmd_export.cpp
  cmd_preregister.cpp
  progress.cpp
  study_checks.cpp
)
target_link_libraries(tava PRIVATE tava::core tava::sim tava::study tava::stats tava::report tava::store tava::server tava::loadtest CLI11::CLI11 tava::warnings)
