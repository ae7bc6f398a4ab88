# cli.report.bytes-of-before: `${TAVA} report --data ${DATA} --out ${OUT}` run in ${WORKDIR} (the data folder's
# name is in report.html as it was given), then every file of ${GOLDEN} must be byte-identical to the one written,
# and the report must have written no file more than golden/'s and figures/.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${TAVA} report --data ${DATA} --out ${OUT} WORKING_DIRECTORY ${WORKDIR} RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "tava report exited with ${rc}:\n${out}${err}")
endif()
file(GLOB golden RELATIVE ${GOLDEN} ${GOLDEN}/*)
file(GLOB written RELATIVE ${OUT} ${OUT}/*)
list(REMOVE_ITEM written figures)
if(NOT golden STREQUAL written)
  message(FATAL_ERROR "files written: ${written}; golden: ${golden}")
endif()
foreach(f IN LISTS golden)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${GOLDEN}/${f} ${OUT}/${f} RESULT_VARIABLE differ)
  if(differ)
    message(FATAL_ERROR "${OUT}/${f} differs from ${GOLDEN}/${f}")
  endif()
endforeach()
