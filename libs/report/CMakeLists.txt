# The study report (Table 1, results text, charts, the offline HTML page), in memory: libs/stats does the
# statistics, libs/study names the measures; `tava report` writes the files, the server serves the page.
find_package(nlohmann_json 3.11 REQUIRED)

add_library(tava_report
  src/participants.cpp
  src/analysis.cpp
  src/render.cpp
  src/preregistration.cpp
  src/report.cpp
)
add_library(tava::report ALIAS tava_report)
target_include_directories(tava_report PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tava_report PUBLIC tava::stats tava::core nlohmann_json::nlohmann_json
                                  PRIVATE tava::study $<BUILD_INTERFACE:tava::warnings>)
