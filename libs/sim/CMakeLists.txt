find_package(Threads REQUIRED)

add_library(tava_sim
  src/participant.cpp
  src/power.cpp
  src/study_runner.cpp
  src/summary.cpp
)
add_library(tava::sim ALIAS tava_sim)
target_include_directories(tava_sim PUBLIC include)
target_link_libraries(tava_sim PUBLIC tava::core tava::study tava::stats PRIVATE tava::warnings Threads::Threads)
