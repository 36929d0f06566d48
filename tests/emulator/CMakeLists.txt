# Tests on the emulated flight computer (tools/fce): the Debian arm64 kernel with vcan0 under
# qemu-system-aarch64. Only in the cross build, whose static aarch64 binaries run on the board.

# The board image, built once per test run (and only rebuilt when its packages or scripts change).
set(ACAS_FCE_IMAGE ${CMAKE_BINARY_DIR}/fce)
add_test(NAME emulator_image COMMAND bash ${PROJECT_SOURCE_DIR}/tools/fce/fce.sh image --out ${ACAS_FCE_IMAGE})
set_tests_properties(emulator_image PROPERTIES FIXTURES_SETUP fce_image LABELS emulator TIMEOUT 600)

# acas_fce_test(NAME SCRIPT guest.sh [PUT HOST_PATH[:GUEST_PATH]...] [CHECK host command...]
#               [CPU cortex-a72|cortex-a76|max] [TIMEOUT seconds] [LABELS ...])
# Boots the board with SCRIPT as /guest/run.sh and the PUT files (generator expressions such as
# $<TARGET_FILE:tgt> work; GUEST_PATH defaults to /guest/NAME). The test fails when the script
# exits non-zero or the CHECK command (run on the host with FCE_OUT set to the directory holding
# what the guest wrote under /out, and console.log) fails.
function(acas_fce_test name)
  cmake_parse_arguments(T "" "SCRIPT;CPU;TIMEOUT" "PUT;CHECK;LABELS" ${ARGN})
  if(NOT T_CPU)
    set(T_CPU cortex-a72)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set(puts)
  foreach(p IN LISTS T_PUT)
    list(APPEND puts --put ${p})
  endforeach()
  add_test(NAME ${name}
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/emulator/fce_test.sh ${CMAKE_CURRENT_BINARY_DIR}/${name}
                   --image ${ACAS_FCE_IMAGE} --script ${T_SCRIPT} --cpu ${T_CPU} --timeout ${T_TIMEOUT} ${puts}
                   -- ${T_CHECK})
  math(EXPR ctest_timeout "${T_TIMEOUT} + 30")
  set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED fce_image LABELS "emulator;${T_LABELS}"
                                          TIMEOUT ${ctest_timeout})
endfunction()

acas_fce_test(emulator_smoke
  SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/smoke_guest.sh
  PUT $<TARGET_FILE:platform_linux_test>
  CHECK bash ${CMAKE_CURRENT_SOURCE_DIR}/smoke_check.sh)

# End to end (issue 4): acas-fc and acas on the board's vcan0 with the fixture of tests/data/e2e
# (a signed blob, its test key, encounters and the x86 evaluator's golden results, which the
# host test e2e_golden_current keeps current). Open loop on cortex-a72 (the neon kernel), closed
# loop on cortex-a76 (neon-dot), the latter also with the look-ahead blob: all the x86
# evaluator's advisories, cycle for cycle.
set(ACAS_E2E_DATA ${PROJECT_SOURCE_DIR}/tests/data/e2e)
set(ACAS_E2E_PUT
  $<TARGET_FILE:acas-fc> $<TARGET_FILE:acas>
  ${CMAKE_CURRENT_SOURCE_DIR}/e2e_guest_lib.sh:/guest/e2e_lib.sh
  ${ACAS_E2E_DATA}:/guest/data)
acas_fce_test(emulator_open_loop
  SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/open_loop_guest.sh
  PUT ${ACAS_E2E_PUT}
  CHECK bash ${CMAKE_CURRENT_SOURCE_DIR}/open_loop_check.sh ${ACAS_E2E_DATA}/open_loop_trace.csv neon
  TIMEOUT 180)
acas_fce_test(emulator_closed_loop
  SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop_guest.sh
  PUT ${ACAS_E2E_PUT}
  CHECK bash ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop_check.sh ${ACAS_E2E_DATA} neon-dot
  CPU cortex-a76
  TIMEOUT 180)
# Faults, one boot: a blob with a flipped bit, frames with a bad CRC or counter, the interface
# down and up, a track that stops mid-encounter (faults_guest.sh has the phases).
acas_fce_test(emulator_faults
  SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/faults_guest.sh
  PUT ${ACAS_E2E_PUT}
  CHECK bash ${CMAKE_CURRENT_SOURCE_DIR}/faults_check.sh
  TIMEOUT 180)
