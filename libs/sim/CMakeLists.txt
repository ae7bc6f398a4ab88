find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)

add_library(tava_sim
  src/calibrate.cpp
  src/participant.cpp
  src/power.cpp
  src/study_runner.cpp
  src/summary.cpp
  src/sweep.cpp
)
add_library(tava::sim ALIAS tava_sim)
target_include_directories(tava_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tava_sim PUBLIC tava::core tava::study tava::stats PRIVATE $<BUILD_INTERFACE:tava::warnings> Threads::Threads PkgConfig::NLOPT)
