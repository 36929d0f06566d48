# ONNX: the protobuf wire format, and import/export of MLPs.
acas_add_test(offline_onnx_test
  SOURCES onnx_wire_test.cc onnx_model_test.cc
  LIBS acas_onnx
  LABELS offline)
