# Browser end-to-end tests of web/ (participant testbed, admin dashboard) against the real server:
# node's built-in test runner drives Debian's headless Chromium (/usr/bin/chromium) through playwright-core.
# scripts/install-deps.sh installs chromium and runs `npm ci` (node_modules/, web/vendor/).
find_program(TAVA_NODE node)
if(NOT TAVA_NODE)
  message(WARNING "e2e: node not found; the browser tests of web/ are not registered")
  return()
endif()

foreach(name participant resume admin admin-login admin-studies phone questionnaires tasks integrity timeouts screen-out a11y a11y-phone a11y-small-phone)
  add_test(NAME e2e_${name} COMMAND ${TAVA_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/${name}.test.mjs)
  set_tests_properties(e2e_${name} PROPERTIES
    ENVIRONMENT "TAVA_BIN=$<TARGET_FILE:tava>;TAVA_WEB=${PROJECT_SOURCE_DIR}/web"
    TIMEOUT 600
    LABELS e2e
    RESOURCE_LOCK e2e_browser)  # one Chromium at a time on the 2-core machines
endforeach()
