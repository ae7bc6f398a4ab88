# The Python module `tava` (docs/python.md): the extension _tava (pybind11) and the pure-Python package around
# it, laid out together in ${CMAKE_BINARY_DIR}/python/tava, so `PYTHONPATH=build/python python3 -c "import tava"`.
# Debian's interpreter by default (its numpy, pandas and pytest are what scripts/install-deps.sh installs),
# even when another python3 comes first on PATH; -DPython3_EXECUTABLE=… chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for and tested with")
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(TAVA_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "PYTHONPATH of the built module")
pybind11_add_module(_tava MODULE src/module.cpp)
target_link_libraries(_tava PRIVATE tava::core tava::study tava::sim tava::warnings)
set_target_properties(_tava PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${TAVA_PYTHON_DIR}/tava)
# The libraries are static; a Python extension is a shared object.
set_target_properties(tava_study tava_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)

foreach(file __init__.py _tables.py __init__.pyi _tava.pyi py.typed)
  configure_file(tava/${file} ${TAVA_PYTHON_DIR}/tava/${file} COPYONLY)
endforeach()
# The interpreter the extension is built for: tava/__init__.py names it when another one imports the module.
configure_file(tava/_build.py.in ${TAVA_PYTHON_DIR}/tava/_build.py @ONLY)
