# Runs the firmware binary with ARGS and checks its exit code and output:
#   cmake -DBIN=... -DARGS="a;b" -DEXPECT_RC=2 -DEXPECT_OUT=regex [-DAPPEND_TO_CONFIG=text -DCONFIG=src -DCOPY=dst] -P cli_check.cmake
# With APPEND_TO_CONFIG, CONFIG is copied to COPY with the text appended first (a bad
# config made from the committed one).
# With REPLACE_FROM and REPLACE_TO, CONFIG is copied to COPY with every REPLACE_FROM
# replaced.
if(DEFINED REPLACE_FROM)
  file(READ ${CONFIG} text)
  string(REPLACE "${REPLACE_FROM}" "${REPLACE_TO}" text "${text}")
  file(WRITE ${COPY} "${text}")
endif()
if(DEFINED APPEND_TO_CONFIG)
  file(READ ${CONFIG} text)
  file(WRITE ${COPY} "${text}${APPEND_TO_CONFIG}\n")
endif()
execute_process(COMMAND ${BIN} ${ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 60)
message("exit ${rc}\nstdout:\n${out}\nstderr:\n${err}")
if(NOT rc STREQUAL EXPECT_RC)
  message(FATAL_ERROR "expected exit ${EXPECT_RC}, got ${rc}")
endif()
if(NOT "${out}${err}" MATCHES "${EXPECT_OUT}")
  message(FATAL_ERROR "output does not match '${EXPECT_OUT}'")
endif()
