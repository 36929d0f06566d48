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
