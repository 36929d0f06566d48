# The git commit recorded in blob manifests, as of build time ("unknown" outside a checkout).
set(ACAS_BUILD_INFO ${CMAKE_CURRENT_BINARY_DIR}/generated/tools/acas/build_info.h)
add_custom_target(acas_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DPROJECT_VERSION=${PROJECT_VERSION}
          -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/build_info.h.in -DOUTPUT=${ACAS_BUILD_INFO}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
  BYPRODUCTS ${ACAS_BUILD_INFO}
  COMMENT "Recording the git commit for blob manifests")

add_executable(acas
  main.cc
  cli_support.cc
  blob_proof.cc
  keygen_command.cc
  import_nnet_command.cc
  export_nnet_command.cc
  onnx_command.cc
  export_command.cc
  blob_command.cc
  encounters_command.cc
  train_command.cc
  eval_command.cc
  verify_command.cc)
target_include_directories(acas PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(acas PRIVATE acas_verify acas_rl acas_eval acas_llcem acas_sim acas_json_schema acas_export acas_quantize acas_nnet acas_onnx acas_model acas_blob
  acas_digest acas_offline_common CLI11::CLI11 nlohmann_json::nlohmann_json)
acas_project_target(acas)
add_dependencies(acas acas_build_info)
# `acas plot` exists only where cairo was found (offline/plot/CMakeLists.txt).
if(TARGET acas_plot)
  target_sources(acas PRIVATE plot_command.cc)
  target_link_libraries(acas PRIVATE acas_plot)
  target_compile_definitions(acas PRIVATE ACAS_HAVE_PLOT)
endif()
# `acas stream`, `acas replay` and `acas decode` exist where the Linux CAN transports do
# (offline/CMakeLists.txt).
if(TARGET acas_stream)
  target_sources(acas PRIVATE stream_command.cc replay_command.cc decode_command.cc)
  target_link_libraries(acas PRIVATE acas_stream)
  target_compile_definitions(acas PRIVATE ACAS_HAVE_STREAM)
endif()
# `acas tune` exists only where SQLite was found (offline/tune/CMakeLists.txt).
if(TARGET acas_study)
  target_sources(acas PRIVATE tune_command.cc)
  target_link_libraries(acas PRIVATE acas_study)
  target_compile_definitions(acas PRIVATE ACAS_HAVE_TUNE)
  if(TARGET acas_study_plot)
    target_link_libraries(acas PRIVATE acas_study_plot)
    target_compile_definitions(acas PRIVATE ACAS_HAVE_STUDY_PLOTS)
  endif()
endif()
