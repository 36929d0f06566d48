# Coverage-guided fuzzing of every parser of untrusted input (README.md here).
#
# Every build: each target's LLVMFuzzerTestOneInput is linked with replay_main.cc and replays the
# committed corpus as an ordinary test (labels unit;fuzz-replay), so the GCC, ASan and aarch64
# presets all run the seeds and the regression inputs.
# ACAS_FUZZ=ON (the clang `fuzz` preset): the same sources are linked with libFuzzer into
# blob_fuzz, blob_resealed_fuzz and nnet_fuzz, and `ctest -L fuzz` runs each for a bounded time.
option(ACAS_FUZZ "Build the libFuzzer targets (clang only; the fuzz preset)" OFF)
set(ACAS_FUZZ_SECONDS 60 CACHE STRING "How long each fuzzer runs under ctest -L fuzz")

set(ACAS_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

function(acas_fuzz_target name)
  cmake_parse_arguments(F "" "CORPUS" "SOURCES;LIBS" ${ARGN})
  if(ACAS_FUZZ)
    add_executable(${name} ${F_SOURCES})
    acas_project_target(${name})
    target_link_libraries(${name} PRIVATE ${F_LIBS})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    # New inputs go to the build tree; the committed corpus is only read.
    set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
    file(MAKE_DIRECTORY ${work})
    add_test(NAME ${name}
      COMMAND ${name} -max_total_time=${ACAS_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
              -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${name}-
              ${work} ${ACAS_FUZZ_CORPUS}/${F_CORPUS})
    math(EXPR limit "${ACAS_FUZZ_SECONDS} + 120")
    set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT ${limit})
  else()
    add_executable(${name}_replay replay_main.cc ${F_SOURCES})
    acas_project_target(${name}_replay)
    target_link_libraries(${name}_replay PRIVATE ${F_LIBS})
    add_test(NAME ${name}_replay COMMAND ${name}_replay ${ACAS_FUZZ_CORPUS}/${F_CORPUS})
    set_tests_properties(${name}_replay PROPERTIES LABELS "unit;fuzz-replay" TIMEOUT 60)
  endif()
endfunction()

acas_fuzz_target(blob_fuzz SOURCES blob_fuzz.cc LIBS acas_blob CORPUS blob)
if(ACAS_BUILD_OFFLINE)
  acas_fuzz_target(blob_resealed_fuzz SOURCES blob_resealed_fuzz.cc LIBS acas_blob acas_export
                   CORPUS blob)
  acas_fuzz_target(nnet_fuzz SOURCES nnet_fuzz.cc LIBS acas_nnet CORPUS nnet)
  acas_fuzz_target(can_fc_fuzz SOURCES can_fc_fuzz.cc LIBS acas_fc acas_export acas_random_network
                   CORPUS can_fc)
  acas_fuzz_target(encounter_file_fuzz SOURCES encounter_file_fuzz.cc LIBS acas_sim
                   CORPUS encounters)
  acas_fuzz_target(float_model_fuzz SOURCES float_model_fuzz.cc LIBS acas_model CORPUS fmlp)
  if(TARGET acas_study)
    acas_fuzz_target(config_json_fuzz SOURCES config_json_fuzz.cc LIBS acas_rl acas_study
                     CORPUS config)
  endif()
  if(TARGET acas_stream)
    acas_fuzz_target(candump_log_fuzz SOURCES candump_log_fuzz.cc LIBS acas_stream CORPUS candump)
  endif()

  # Regenerates the blob seeds: make_blob_seeds tests/fuzz/corpus/blob
  if(NOT ACAS_FUZZ)
    add_executable(make_blob_seeds make_blob_seeds.cc)
    acas_project_target(make_blob_seeds)
    target_link_libraries(make_blob_seeds PRIVATE acas_export acas_random_network)
  endif()
endif()
