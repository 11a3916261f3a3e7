# Runs GEN with ARGS into OUT, then checks it against the committed copy: COMMITTED must equal it
# byte for byte, or DOC must contain it verbatim. On a mismatch it says how to regenerate.
execute_process(COMMAND ${GEN} ${ARGS} -o ${OUT} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${GEN} ${ARGS} failed (${rc})")
endif()
if(DEFINED COMMITTED)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT} ${COMMITTED} RESULT_VARIABLE differ)
  if(NOT differ EQUAL 0)
    message(FATAL_ERROR "${COMMITTED} is not what the codec generates (${OUT}); regenerate it:\n"
                        "  ${GEN} ${ARGS} -o ${COMMITTED}")
  endif()
  message("${COMMITTED}: in sync with the codec")
else()
  file(READ ${OUT} generated)
  file(READ ${DOC} doc)
  string(FIND "${doc}" "${generated}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${DOC} does not contain the table generated; replace its table with ${OUT}\n"
                        "  (${GEN} ${ARGS})")
  endif()
  message("${DOC}: the generated table is in sync")
endif()
