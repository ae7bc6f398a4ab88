# package.publish (publish_test.sh): the README's publish workflow; every datapackage.json validated by the npm
# `datapackage` library (validate.mjs; scripts/install-deps.sh runs `npm ci`). cli.codebook.docs: docs/data.md's
# codebook blocks are the column tables' (`tava codebook --check`).
find_program(TAVA_NODE node)
if(TAVA_NODE)
  add_test(NAME package.publish COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/publish_test.sh $<TARGET_FILE:tava> ${TAVA_NODE})
  set_tests_properties(package.publish PROPERTIES TIMEOUT 120 LABELS integration)
endif()
add_test(NAME cli.codebook.docs COMMAND $<TARGET_FILE:tava> codebook --check ${PROJECT_SOURCE_DIR}/docs/data.md)
set_tests_properties(cli.codebook.docs PROPERTIES LABELS integration)
