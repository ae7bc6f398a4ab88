# Statistics for study data: RFC 4180 CSV reading, descriptives, one-way repeated-measures ANOVA with
# sphericity diagnostics and corrections, paired comparisons, APA-style formatting, tables and SVG charts.
# Knows nothing about trust; depends on the standard library, Boost.Math (header-only) and libs/core's error
# types (DataError is an InvalidInput).
find_package(Boost 1.74 REQUIRED)

add_library(tava_stats
  src/csv.cpp
  src/descriptives.cpp
  src/distributions.cpp
  src/effect_sizes.cpp
  src/format.cpp
  src/rm_anova.cpp
  src/svg.cpp
  src/table.cpp
)
add_library(tava::stats ALIAS tava_stats)
target_include_directories(tava_stats PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(tava_stats PUBLIC cxx_std_20)
target_link_libraries(tava_stats PUBLIC tava::core PRIVATE $<BUILD_INTERFACE:tava::warnings> Boost::headers)
set_target_properties(tava_stats PROPERTIES POSITION_INDEPENDENT_CODE ON)
