# tava_report_tests (ctest: report.<Suite>.<Test>): libs/report's build_report against the files `tava report`
# wrote before the report moved into the library (golden/), its errors, the server's in-memory path
# (tables_from_csv), the participants table and the questionnaire scores on hand-made data (data/questionnaires).
add_executable(tava_report_tests report_test.cpp preregistration_test.cpp)
target_link_libraries(tava_report_tests PRIVATE tava::report GTest::gtest_main tava::warnings)
gtest_discover_tests(tava_report_tests TEST_PREFIX report. PROPERTIES LABELS unit ENVIRONMENT "TAVA_REPORT_TESTS=${CMAKE_CURRENT_SOURCE_DIR}")

# `tava report` itself: a folder without participants.csv or questionnaire columns gives golden/'s bytes (the
# report of before); the hand-made questionnaires folder gives the participants line and the TLX rows.
add_test(NAME cli.report.bytes-of-before
         COMMAND ${CMAKE_COMMAND} -DTAVA=$<TARGET_FILE:tava> -DWORKDIR=${CMAKE_CURRENT_SOURCE_DIR}/data -DDATA=exp2-missions
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/exp2-missions-report
                 -DGOLDEN=${CMAKE_CURRENT_SOURCE_DIR}/golden/exp2-missions -P ${CMAKE_CURRENT_SOURCE_DIR}/compare.cmake)
set_tests_properties(cli.report.bytes-of-before PROPERTIES TIMEOUT 60 LABELS cli)
tava_cli_check(NAME report.participants
               ARGS report --data ${CMAKE_CURRENT_SOURCE_DIR}/data/questionnaires
                    --out ${CMAKE_CURRENT_BINARY_DIR}/questionnaires-report
               MATCH "\\(20 files\\)" "participants: N = 5; age 24\\.00 ± 3\\.92 \\(range 20–29\\); gender: Female 2, Male 1, Non-binary 1"
                     "NASA-TLX: effort: F\\(2, 8\\) = 24\\.54, p < \\.001"
                     "NASA-TLX: physical demand: skipped, column 'tlx_physical' is empty")

# simulate → report on the three-objective, three-action example: the report finds the three objectives (the
# labels and units of the folder's study.toml) in its text, its Objectives table and its HTML page.
set(DRONE_BATTERY ${CMAKE_CURRENT_BINARY_DIR}/drone-battery)
tava_cli_check(NAME report.drone-battery.simulate
               ARGS simulate --study ${PROJECT_SOURCE_DIR}/examples/studies/drone-battery.toml --participants 12
                    --seed 1 --out ${DRONE_BATTERY}
               MATCH "wrote .*missions\\.csv")
set_tests_properties(cli.report.drone-battery.simulate PROPERTIES FIXTURES_SETUP drone-battery-data)
tava_cli_check(NAME report.drone-battery
               ARGS report --data ${DRONE_BATTERY}
               MATCH "drone-battery \\(12 participants\\)" "objectives:" "End health \\(points\\): F\\(" "End time \\(s\\): F\\("
                     "End battery \\(%\\): F\\(" "Estimated battery weight, absolute error: non-learner ")
set_tests_properties(cli.report.drone-battery PROPERTIES FIXTURES_REQUIRED drone-battery-data
                                                         FIXTURES_SETUP drone-battery-report)
add_test(NAME cli.report.drone-battery.files
         COMMAND ${CMAKE_COMMAND} -DREPORT=${DRONE_BATTERY}/report -P ${CMAKE_CURRENT_SOURCE_DIR}/objectives.cmake)
set_tests_properties(cli.report.drone-battery.files PROPERTIES FIXTURES_REQUIRED drone-battery-report LABELS cli)

# A study.toml this tava cannot read (here an unknown key): a note, and the objectives named by missions.csv's
# columns (data/unreadable-study: data/three-objectives' missions.csv).
tava_cli_check(NAME report.unreadable-study
               ARGS report --data ${CMAKE_CURRENT_SOURCE_DIR}/data/unreadable-study
                    --out ${CMAKE_CURRENT_BINARY_DIR}/unreadable-study-report
               MATCH "note: study\\.toml not used \\(objectives named by missions\\.csv's columns\\): .*no_such_key"
                     "End health: F\\(2, 6\\) = 31\\.94, p < \\.001" "End battery: F\\(")
