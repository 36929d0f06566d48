# The float32 MLP (Eigen) and its model file.
add_library(acas_model STATIC
  float_mlp.cc
  float_model_file.cc)
target_include_directories(acas_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_model PUBLIC Eigen3::Eigen acas_mlp PRIVATE acas_blob acas_offline_common)
acas_project_target(acas_model)
