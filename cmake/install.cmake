# cmake --install (and cpack, packaging/cpack.cmake), in two components:
#   development  the libraries core, stats, study, sim, report with their headers, as the CMake package `tava`
#                (lib/cmake/tava: tavaConfig.cmake, its version file, the exported targets tava::core, …) and the
#                pkg-config file tava.pc (examples/cpp-consumer uses both);
#   runtime      bin/tava, the browser pages with their vendor files (share/tava/web), the systemd unit
#                (lib/systemd/system), the nginx site and the default study (share/tava/deploy), the example
#                studies (share/tava/examples/studies).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(TAVA_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/tava)
set(tava_components core stats study sim report)
foreach(c IN LISTS tava_components)
  set_target_properties(tava_${c} PROPERTIES EXPORT_NAME ${c})
  target_include_directories(tava_${c} INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/libs/${c}/include/tava DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          COMPONENT development)
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/libs/core/include/tava/core/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tava/core COMPONENT development)
install(TARGETS tava_core tava_stats tava_study tava_sim tava_report EXPORT tavaTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
install(EXPORT tavaTargets NAMESPACE tava:: DESTINATION ${TAVA_INSTALL_CMAKEDIR} COMPONENT development)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/tavaConfig.cmake.in ${PROJECT_BINARY_DIR}/tavaConfig.cmake
                              INSTALL_DESTINATION ${TAVA_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tavaConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/tavaConfig.cmake ${PROJECT_BINARY_DIR}/tavaConfigVersion.cmake
        DESTINATION ${TAVA_INSTALL_CMAKEDIR} COMPONENT development)
# tava.pc: the libraries in link order (static: their dependencies are Requires, not Requires.private).
# Relocatable: its prefix is found from its own folder (cmake --install --prefix DIR).
file(RELATIVE_PATH TAVA_PC_PREFIX_FROM_PCDIR /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
configure_file(${CMAKE_CURRENT_LIST_DIR}/tava.pc.in ${PROJECT_BINARY_DIR}/tava.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/tava.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT development)

if(TAVA_SERVER)
  install(TARGETS tava RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
  # The pages need their vendor files (jsPsych, copied into web/vendor by `npm ci`): without them the
  # participant page would stay on "Loading…", so the install stops instead.
  install(CODE "if(NOT EXISTS \"${PROJECT_SOURCE_DIR}/web/vendor/jspsych.js\")
    message(FATAL_ERROR \"install: ${PROJECT_SOURCE_DIR}/web/vendor/ has no jspsych.js: run 'npm ci' (scripts/install-deps.sh run) first\")
  endif()" COMPONENT runtime)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tava/web COMPONENT runtime
          PATTERN README.md EXCLUDE PATTERN tools EXCLUDE)
  install(FILES ${PROJECT_SOURCE_DIR}/docs/deploy/nginx.conf ${PROJECT_SOURCE_DIR}/packaging/study.toml
          DESTINATION ${CMAKE_INSTALL_DATADIR}/tava/deploy COMPONENT runtime)
  install(FILES ${PROJECT_SOURCE_DIR}/packaging/tava.service DESTINATION lib/systemd/system COMPONENT runtime)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/studies DESTINATION ${CMAKE_INSTALL_DATADIR}/tava/examples
          COMPONENT runtime)
endif()
