# ONNX in and out for MLPs: a protobuf wire reader/writer, the ONNX messages an MLP needs, and
# the graph <-> FloatMlp mapping. No protobuf library: see README.md.
add_library(acas_onnx STATIC onnx_wire.cc onnx_proto.cc onnx_model.cc)
target_include_directories(acas_onnx PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(acas_onnx PUBLIC acas_model PRIVATE acas_offline_common)
acas_project_target(acas_onnx)
