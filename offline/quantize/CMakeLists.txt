# The owning int8 model, post-training quantization of a FloatMlp, and the float/int8 comparison
# through the runtime engine.
add_library(acas_quantize STATIC
  quantized_model.cc
  fixed_point.cc
  quantize.cc
  compare.cc)
target_include_directories(acas_quantize PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_quantize PUBLIC acas_mlp acas_model)
acas_project_target(acas_quantize)
