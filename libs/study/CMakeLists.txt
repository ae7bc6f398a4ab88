find_package(nlohmann_json 3.11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPLUSPLUS REQUIRED IMPORTED_TARGET tomlplusplus)

set(tava_data_dir ${PROJECT_SOURCE_DIR}/data/bhat2022-trust-params)
set(tava_embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_data.cpp)
add_custom_command(
  OUTPUT ${tava_embedded}
  COMMAND ${CMAKE_COMMAND} -DOUT=${tava_embedded}
          "-DFILES=bdm.json=${tava_data_dir}/bdm.json\;disbeliever.json=${tava_data_dir}/disbeliever.json\;oscillator.json=${tava_data_dir}/oscillator.json"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embedded_data.cmake
  DEPENDS ${tava_data_dir}/bdm.json ${tava_data_dir}/disbeliever.json ${tava_data_dir}/oscillator.json
          ${CMAKE_CURRENT_SOURCE_DIR}/embedded_data.cmake
  COMMENT "Embedding the population data")

add_library(tava_study
  src/codebook.cpp
  src/dataset.cpp
  src/distributions.cpp
  src/duration.cpp
  src/experiment.cpp
  src/files.cpp
  src/measures.cpp
  src/params.cpp
  src/population.cpp
  src/preregistration.cpp
  src/prior_file.cpp
  src/prior_learning.cpp
  src/json_input.cpp
  src/questionnaire.cpp
  src/battery.cpp
  src/study.cpp
  src/study_toml.cpp
  src/task.cpp
  src/versions.cpp
  ${tava_embedded}
)
add_library(tava::study ALIAS tava_study)
target_include_directories(tava_study PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> PRIVATE src)
target_link_libraries(tava_study PUBLIC tava::core nlohmann_json::nlohmann_json PRIVATE tava::stats $<BUILD_INTERFACE:tava::warnings> PkgConfig::TOMLPLUSPLUS)
