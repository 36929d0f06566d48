# Compile rules shared by every project target. Third-party code never gets these flags.

# The path from inputs to int8 values must round identically on x86-64 and aarch64.
set(ACAS_COMMON_FLAGS -Wall -Wextra -Werror -ffp-contract=off)
if(ACAS_SANITIZE)
  list(APPEND ACAS_COMMON_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
       -fno-omit-frame-pointer)
  set(ACAS_SANITIZE_LINK -fsanitize=address,undefined)
endif()

# Project code of any kind: warnings as errors.
function(acas_project_target target)
  target_compile_options(${target} PRIVATE ${ACAS_COMMON_FLAGS})
  if(ACAS_SANITIZE)
    target_link_options(${target} PRIVATE ${ACAS_SANITIZE_LINK})
  endif()
endfunction()

# Flight code: additionally no exceptions and no RTTI (DESIGN.md, runtime rules).
function(acas_runtime_target target)
  acas_project_target(${target})
  target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti)
endfunction()

# Tests run the same way on the host and, through CMAKE_CROSSCOMPILING_EMULATOR, on aarch64.
function(acas_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  acas_project_target(${name})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "unit;${T_LABELS}")
endfunction()
