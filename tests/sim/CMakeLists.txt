add_executable(tava_sim_tests sim_test.cpp power_io_test.cpp params_test.cpp calibrate_test.cpp)
target_link_libraries(tava_sim_tests PRIVATE tava::sim tava::study GTest::gtest_main tava::warnings)
gtest_discover_tests(tava_sim_tests DISCOVERY_TIMEOUT 60)
target_compile_definitions(tava_sim_tests PRIVATE TAVA_SIM_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
