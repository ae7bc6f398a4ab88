# tava_study_tests: libs/study — the study-file parameter descriptors (params.hpp) against the stored
# definitions of the presets (golden/), the study file's round trip and errors, the measures of Table 1, and the
# atomic file writer; the data rows' columns (JSON and CSV) and the compiled Experiment.
add_executable(tava_study_tests codebook_test.cpp params_test.cpp study_file_test.cpp measures_files_test.cpp experiment_test.cpp rows_test.cpp questionnaire_test.cpp task_test.cpp duration_test.cpp json_input_test.cpp)
target_link_libraries(tava_study_tests PRIVATE tava::study tava::stats tava::test_support GTest::gtest_main tava::warnings)
target_compile_definitions(tava_study_tests PRIVATE TAVA_STUDY_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(tava_study_tests DISCOVERY_TIMEOUT 30 PROPERTIES LABELS unit)
