find_package(Boost 1.74 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)

add_library(tava_core
  src/behaviour.cpp
  src/config.cpp
  src/error.cpp
  src/irl.cpp
  src/layout.cpp
  src/mdp.cpp
  src/queries.cpp
  src/rng.cpp
  src/scenario.cpp
  src/session.cpp
  src/strategy.cpp
  src/trust.cpp
)
add_library(tava::core ALIAS tava_core)
# tava/core/version.hpp: the version of project(VERSION) in the top-level CMakeLists.txt, the one source.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/tava/core/version.hpp @ONLY)
target_include_directories(tava_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
target_compile_features(tava_core PUBLIC cxx_std_20)
target_link_libraries(tava_core PRIVATE $<BUILD_INTERFACE:tava::warnings> Boost::headers PkgConfig::NLOPT)
set_target_properties(tava_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
