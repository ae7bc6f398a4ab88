add_executable(tava_sim_tests sim_test.cpp power_io_test.cpp calibrate_test.cpp sweep_test.cpp)
target_link_libraries(tava_sim_tests PRIVATE tava::sim tava::study GTest::gtest_main tava::warnings)
gtest_discover_tests(tava_sim_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
