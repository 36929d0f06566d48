# The MIT Lincoln Laboratory correlated encounter model (data/encounter-models/): the model file's
# reader, its sampler, and the conversion of a sample to the simulator's encounters.
add_library(acas_llcem STATIC
  model.cc
  sampler.cc
  trajectory.cc
  generator.cc)
target_include_directories(acas_llcem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_llcem PUBLIC acas_sim acas_offline_common acas_digest
  nlohmann_json::nlohmann_json)
# The bundled model, so that a build tree finds it without arguments.
target_compile_definitions(acas_llcem PRIVATE
  ACAS_LLCEM_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/data/encounter-models/cor_v1.txt")
acas_project_target(acas_llcem)
