# Runs CMD with ARGS (a ;-list), checks its exit code against EXPECT and, if REGEX is not empty,
# that stdout + stderr match it. The command-line tests of comanip-passivity, comanip-sim and comanip-can.
execute_process(COMMAND ${CMD} ${ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL EXPECT)
  message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT}")
endif()
if(NOT "${REGEX}" STREQUAL "" AND NOT "${out}${err}" MATCHES "${REGEX}")
  message(FATAL_ERROR "output does not match: ${REGEX}")
endif()
