# Compile rules shared by every project target. Third-party code never gets these flags.

# The path from inputs to int8 values must round identically on x86-64 and aarch64.
set(ACAS_COMMON_FLAGS -Wall -Wextra -Werror -ffp-contract=off)
if(ACAS_SANITIZE)
  list(APPEND ACAS_COMMON_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
       -fno-omit-frame-pointer)
  set(ACAS_SANITIZE_LINK -fsanitize=address,undefined)
endif()

function(acas_common_flags target)
  target_compile_options(${target} PRIVATE ${ACAS_COMMON_FLAGS})
  if(ACAS_SANITIZE)
    target_link_options(${target} PRIVATE ${ACAS_SANITIZE_LINK})
  endif()
endfunction()

# Toolchain code, tools and tests: warnings as errors, and the build machine's full instruction
# set (ACAS_OFFLINE_NATIVE), so that Eigen's training products use AVX-512 / FMA where the CPU has
# them. Flight code never gets it: it is built for the baseline ISA and picks SIMD kernels at run
# time. Every offline target gets the same flags, so no Eigen template is instantiated twice with
# different instruction sets (the linker would keep either one).
function(acas_project_target target)
  acas_common_flags(${target})
  # Offline sources share heavy headers (Eigen, nlohmann::json, CLI11): compiled in batches, each
  # batch parses and instantiates them once. Flight code never gets this: its kernel files enable
  # wide instruction sets with pragmas that must not reach a neighbouring file.
  if(ACAS_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
  if(ACAS_OFFLINE_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
    # GCC 12 flags the deliberately undefined registers of its own AVX-512 intrinsics headers
    # (_mm512_undefined_*) as Eigen inlines them (GCC PR 105593, fixed in GCC 13). The flight
    # code keeps these warnings; they are off only for the native-ISA targets.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      target_compile_options(${target} PRIVATE -Wno-uninitialized -Wno-maybe-uninitialized)
    endif()
  endif()
  # OpenMP on every offline target or none: Eigen's product code differs with and without it,
  # and the linker keeps one instantiation for the whole program. Passed to the link as a flag,
  # so that a static build gets the static libgomp.
  if(OpenMP_CXX_FOUND)
    target_compile_options(${target} PRIVATE ${OpenMP_CXX_FLAGS})
    target_link_options(${target} PRIVATE ${OpenMP_CXX_FLAGS})
  endif()
  # GCC 12 at -O3 reports overlapping copies inside std::string's operator+ (its own header,
  # PR 105329, fixed in GCC 13). The flight code uses no std::string and keeps the warning.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
endfunction()

# Flight code: no exceptions and no RTTI (DESIGN.md, runtime rules), baseline ISA.
function(acas_runtime_target target)
  acas_common_flags(${target})
  target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti)
endfunction()

# Tests run the same way on the host and, through CMAKE_CROSSCOMPILING_EMULATOR, on aarch64.
function(acas_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  acas_project_target(${name})
  target_link_libraries(${name} PRIVATE ${T_LIBS} acas_gtest_main)
  add_test(NAME ${name} COMMAND ${name})
  # acas_gtest_main exits 77 when a test skipped and none failed: CTest shows it as Skipped.
  set_tests_properties(${name} PROPERTIES LABELS "unit;${T_LABELS}" SKIP_RETURN_CODE 77)
endfunction()

# The tests of binary `binary` that match gtest filter `filter` become a CTest entry of their
# own, `name` (same labels), and leave the binary's main entry: what may skip on some hosts
# shows as Skipped by itself, while the rest of the binary still counts as Passed.
function(acas_split_test binary name filter)
  get_test_property(${binary} LABELS labels)
  set_property(TEST ${binary} APPEND PROPERTY ENVIRONMENT "GTEST_FILTER=-${filter}")
  add_test(NAME ${name} COMMAND ${binary} --gtest_filter=${filter})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" SKIP_RETURN_CODE 77)
endfunction()
