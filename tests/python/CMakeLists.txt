# python.pytest: the pytest suite of the Python module, run from this build folder (not the source tree) with
# the built package on PYTHONPATH; TAVA_CLI is the built `tava`, which the suite compares against.
add_test(NAME python.pytest
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python.pytest PROPERTIES
                     ENVIRONMENT "PYTHONPATH=${TAVA_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;TAVA_CLI=$<TARGET_FILE:tava>;TAVA_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                     TIMEOUT 300 LABELS python)
