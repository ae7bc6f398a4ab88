# tava_stats_tests: known-answer tests against R/afex golden fixtures and a published SPSS example,
# properties, degenerate data, the CSV reader, formatting, tables and charts; CLI tests of `tava stats`
# and `tava report` (exit codes, messages, JSON keys, files written).
find_package(nlohmann_json 3.11 REQUIRED)

add_executable(tava_stats_tests
  anova_test.cpp
  csv_test.cpp
  effect_sizes_test.cpp
  fixtures_test.cpp
  format_test.cpp
  svg_table_test.cpp
)
target_link_libraries(tava_stats_tests PRIVATE tava::stats tava::warnings nlohmann_json::nlohmann_json
                                               GTest::gtest_main)
# The fixtures' location is a runtime setting (environment variable TAVA_STATS_FIXTURES), not compiled in.
gtest_discover_tests(tava_stats_tests
  PROPERTIES LABELS unit ENVIRONMENT "TAVA_STATS_FIXTURES=${CMAKE_CURRENT_SOURCE_DIR}/fixtures")

# CLI tests (tests/support/cli.cmake): `tava stats anova` (JSON keys and values, exit code 2 with a message
# naming the row or participant; undefined and infinite statistics are null and "inf") and `tava report`
# (report_cli_test.sh).
set(STATS_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
tava_cli_check(NAME stats_anova_json_keys NONFINITE_OK ARGS stats anova ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/ucla_spss_k3_n5.csv --subject subject --within condition --dv y --json
  MATCH "^\\{\"anova\":\\{\"F\":4\\.7245590230664[0-9]*,\"df1\":2\\.0,\"df2\":8\\.0,\"generalized_eta_squared\":0\\.43112734476[0-9]*,\"ms_effect\":464\\.2666[0-9]*,\"ms_error\":98\\.2666[0-9]*,\"p\":0\\.0441841012[0-9]*,\"partial_eta_squared\":0\\.5415241057[0-9]*,\"ss_effect\":928\\.5333[0-9]*,\"ss_error\":786\\.1333[0-9]*,\"ss_subjects\":439\\.0666[0-9]*\\},\"conditions\":\\[\\{\"mean\":100\\.0,\"n\":5,\"name\":\"cond1\",\"sd\":7\\.07106781[0-9]*,\"se\":3\\.16227766[0-9]*\\},.*\"greenhouse_geisser\":\\{\"df1\":1\\.2686434[0-9]*,\"df2\":5\\.0745736[0-9]*,\"epsilon\":0\\.6343217[0-9]*,\"p\":0\\.07726439[0-9]*\\},\"huynh_feldt\":\\{\"df1\":1\\.5901318[0-9]*,\"df2\":6\\.3605272[0-9]*,\"epsilon\":0\\.7950659[0-9]*,\"epsilon_raw\":0\\.7950659[0-9]*,\"p\":0\\.0602702[0-9]*\\},\"k_levels\":3,\"mauchly\":\\{\"chi_square\":2\\.5775141[0-9]*,\"df\":2\\.0,\"p\":0\\.2756131[0-9]*,\"w\":0\\.4235128[0-9]*\\},\"n_participants\":5,\"pairwise\":\\[\\{\"a\":\"cond1\",\"b\":\"cond2\",\"cohens_dz\":0\\.2390457[0-9]*,\"cohens_dz_ci\":\\{\"level\":0\\.95,\"lower\":-0\\.66577897[0-9]*,\"upper\":1\\.11618818[0-9]*\\},\"df\":4\\.0,\"mean_difference\":2\\.0,\"mean_difference_ci\":\\{\"level\":0\\.95,\"lower\":-8\\.38850633[0-9]*,\"upper\":12\\.38850633[0-9]*\\},\"p\":0\\.6213082[0-9]*,\"p_bonferroni\":1\\.0,\"sd_difference\":8\\.3666002[0-9]*,\"t\":0\\.5345224[0-9]*\\},.*\"parameters\":.*\"reported\":\\{\"correction\":\"none\",\"df1\":2\\.0,\"df2\":8\\.0,\"p\":0\\.0441841012[0-9]*,\"partial_eta_squared_ci\":\\{\"level\":0\\.9,\"lower\":0\\.01481149377[0-9]*,\"upper\":0\\.75348240[0-9]*\\}\\}\\}")
tava_cli_check(NAME stats_anova_human ARGS stats anova ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/ucla_spss_k3_n5.csv --subject subject --within condition --dv y
  MATCH "F\\(2, 8\\) = 4\\.72, p = \\.044.*W = 0\\.4235, chi-square\\(2\\) = 2\\.5775.*Greenhouse-Geisser: epsilon = 0\\.6343, F\\(1\\.27, 5\\.07\\) = 4\\.72, p = \\.077.*cond2 − cond3: mean difference −17\\.6000")
tava_cli_check(NAME stats_anova_infinite_t NONFINITE_OK ARGS stats anova ${STATS_DATA}/constant_difference.csv --subject id --within strategy --dv score --json
  MATCH "\"anova\":\\{\"F\":\"inf\",.*\"p\":0\\.0,.*\"mauchly\":\\{\"chi_square\":null,\"df\":null,\"p\":null,\"w\":null\\}.*\"cohens_dz\":\"-inf\",.*\"p\":0\\.0,\"p_bonferroni\":0\\.0,\"sd_difference\":0\\.0,\"t\":\"-inf\"")
tava_cli_check(NAME stats_anova_missing_level RC 2 ARGS stats anova ${STATS_DATA}/missing_level.csv --subject id --within strategy --dv score
  MATCH "missing_level\\.csv: participant 'b' \\(first seen in row 4\\) has no row for strategy 'Y'")
tava_cli_check(NAME stats_anova_duplicate RC 2 ARGS stats anova ${STATS_DATA}/duplicate.csv --subject id --within strategy --dv score
  MATCH "duplicate\\.csv row 6: duplicate row for participant 'a' at strategy 'X' \\(first given in row 2\\)")
tava_cli_check(NAME stats_anova_non_numeric RC 2 ARGS stats anova ${STATS_DATA}/non_numeric.csv --subject id --within strategy --dv score
  MATCH "non_numeric\\.csv row 4, column 'score': 'one' is not a finite number")
tava_cli_check(NAME stats_anova_one_participant RC 2 ARGS stats anova ${STATS_DATA}/one_participant.csv --subject id --within strategy --dv score
  MATCH "1 participant\\(s\\) with a value at every level of 'strategy'; a repeated-measures ANOVA needs at least 2")
tava_cli_check(NAME stats_anova_one_level RC 2 ARGS stats anova ${STATS_DATA}/one_level.csv --subject id --within strategy --dv score
  MATCH "column 'strategy' has 1 level \\('X'\\); a repeated-measures ANOVA needs at least 2")
tava_cli_check(NAME stats_anova_missing_column RC 2 ARGS stats anova ${STATS_DATA}/one_level.csv --subject id --within strategy --dv trust
  MATCH "no column 'trust' \\(columns: id, strategy, score\\)")
tava_cli_check(NAME stats_anova_missing_file RC 2 ARGS stats anova ${STATS_DATA}/nope.csv --subject id --within strategy --dv trust
  MATCH "nope\\.csv: cannot open file for reading")
tava_cli_check(NAME stats_anova_help_documents_inf NONFINITE_OK ARGS stats anova --help
  MATCH "null.*\"inf\" / \"-inf\"")

add_test(NAME cli.report COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/report_cli_test.sh $<TARGET_FILE:tava>
                                    ${STATS_DATA}/report ${CMAKE_CURRENT_BINARY_DIR}/report-out)
set_tests_properties(cli.report PROPERTIES PASS_REGULAR_EXPRESSION "report_cli_test: ok")
