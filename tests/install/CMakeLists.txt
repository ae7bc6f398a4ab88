# install.cpp-consumer: `cmake --install` of this build's development component into a temporary prefix, then
# examples/cpp-consumer built against it twice — find_package(tava COMPONENTS core) and pkg-config tava — and run:
# its one solve must print the known answer (tests/install/consumer_test.sh).
add_test(NAME install.cpp-consumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CXX_COMPILER})
set_tests_properties(install.cpp-consumer PROPERTIES TIMEOUT 180 LABELS install)
