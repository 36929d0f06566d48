add_library(acas_quantize STATIC
  quantized_model.cc)
target_include_directories(acas_quantize PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_quantize PUBLIC acas_mlp)
acas_project_target(acas_quantize)
