# Unit tests of the core library (and the simulated participant): one GoogleTest executable.
add_executable(tava_core_tests
  scenario_test.cpp
  behaviour_test.cpp
  trust_test.cpp
  trust_fit_test.cpp
  mdp_test.cpp
  irl_test.cpp
  rng_layout_test.cpp
  session_test.cpp
  queries_test.cpp
  multi_objective_test.cpp
)
target_link_libraries(tava_core_tests PRIVATE tava::core tava::sim GTest::gtest_main tava::warnings)
gtest_discover_tests(tava_core_tests DISCOVERY_TIMEOUT 30 PROPERTIES LABELS unit)
