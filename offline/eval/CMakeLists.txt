# Closed-loop evaluation: policies (int8 runtime engine, blob, float, unequipped), batched flying
# of encounter sets (closed or open loop, with a per-cycle advisory trace), metrics with confidence
# intervals and the paper's score.
add_library(acas_eval STATIC armed_blob.cc policy.cc evaluate.cc stratified_estimate.cc trace.cc)
target_include_directories(acas_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_eval PUBLIC acas_sim acas_quantize acas_blob acas_threat acas_model
  nlohmann_json::nlohmann_json)
acas_project_target(acas_eval)
