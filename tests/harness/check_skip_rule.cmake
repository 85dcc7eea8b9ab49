# Proves the skip rule of docs/testing.md on a real suite: runs SUITE (a test executable) with
# ANIMA_MOTIONDATA naming no folder, once as a CI run and once as a local one.
#   cmake -DSUITE=<exe> -DCASE=<doctest test case name> -DNOWHERE=<absent path> -P check_skip_rule.cmake
# CI=true:  the case must exit non-zero, print "skipped in CI (CI=true)", and print no
#           "ANIMA-SKIP" (which ctest's SKIP_REGULAR_EXPRESSION would turn into a skip).
# CI unset: the case must exit 0 and print "ANIMA-SKIP: ../shared/motiondata is absent", which is
#           what makes ctest report it as skipped, with its reason.
# Also, with MODE=unavailable and WHAT=<text>: a placeholder for a suite that is not built here
# (e.g. the render suite without anima-game): a skip outside CI, a failure in CI.
if(MODE STREQUAL "unavailable")
  if("$ENV{CI}" MATCHES "^([Tt][Rr][Uu][Ee]|1)$")
    message(FATAL_ERROR "skipped in CI (CI=true): ${WHAT}")
  endif()
  message("ANIMA-SKIP: ${WHAT}")
  return()
endif()

if(NOT SUITE OR NOT CASE OR NOT NOWHERE)
  message(FATAL_ERROR "check_skip_rule.cmake needs -DSUITE=<exe>, -DCASE=<test case>, -DNOWHERE=<path>")
endif()
set(nowhere "${NOWHERE}")
if(EXISTS "${nowhere}")
  message(FATAL_ERROR "${nowhere} exists; it must not")
endif()

execute_process(
  COMMAND ${CMAKE_COMMAND} -E env CI=true ANIMA_MOTIONDATA=${nowhere}
          ${SUITE} "--test-case=${CASE}"
  RESULT_VARIABLE ci_rc OUTPUT_VARIABLE ci_out ERROR_VARIABLE ci_out)
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env --unset=CI ANIMA_MOTIONDATA=${nowhere}
          ${SUITE} "--test-case=${CASE}"
  RESULT_VARIABLE local_rc OUTPUT_VARIABLE local_out ERROR_VARIABLE local_out)

set(problems "")
if(NOT ci_rc MATCHES "^[0-9]+$" OR ci_rc EQUAL 0)
  string(APPEND problems "CI=true: exit status '${ci_rc}', expected a non-zero number\n")
endif()
if(NOT ci_out MATCHES "skipped in CI \\(CI=true\\)")
  string(APPEND problems "CI=true: no 'skipped in CI (CI=true)' in the output\n")
endif()
if(ci_out MATCHES "ANIMA-SKIP")
  string(APPEND problems "CI=true: the output holds ANIMA-SKIP, so ctest would report a skip\n")
endif()
if(NOT ci_out MATCHES "test cases: *1 \\| *0 passed \\| *1 failed")
  string(APPEND problems "CI=true: doctest did not report exactly one failed test case\n")
endif()
if(NOT local_rc EQUAL 0)
  string(APPEND problems "CI unset: exit status '${local_rc}', expected 0\n")
endif()
if(NOT local_out MATCHES "ANIMA-SKIP: \\.\\./shared/motiondata is absent")
  string(APPEND problems "CI unset: no 'ANIMA-SKIP: ../shared/motiondata is absent' in the output\n")
endif()
if(NOT local_out MATCHES "test cases: *1 \\|")
  string(APPEND problems "CI unset: doctest did not run exactly one test case\n")
endif()
if(problems)
  message(FATAL_ERROR "skip rule broken:\n${problems}--- CI=true output:\n${ci_out}\n"
                      "--- CI unset output:\n${local_out}")
endif()
message("skip rule holds: CI=true exits ${ci_rc} with a failure, CI unset exits 0 with ANIMA-SKIP")
