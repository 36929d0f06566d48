// The ONNX messages an MLP needs (onnx/onnx.proto, IR version 3 and later): ModelProto,
// GraphProto, NodeProto, AttributeProto, TensorProto, ValueInfoProto, decoded from and encoded
// to the protobuf wire format. Fields outside this subset are skipped when read; what they mean
// for the network is judged by onnx_model.h, which refuses what it cannot represent.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace acas::offline {

// TensorProto.DataType and AttributeProto.AttributeType values used here.
inline constexpr std::int32_t kOnnxFloat = 1;
inline constexpr std::int32_t kOnnxAttributeFloat = 1;
inline constexpr std::int32_t kOnnxAttributeInt = 2;

// Kept as stored (raw_data or float_data) until a node uses it, so that an unsupported tensor is
// reported with the node that reads it.
struct OnnxTensor {
  std::string name;
  std::vector<std::int64_t> dims;
  std::int32_t data_type = 0;
  std::vector<float> float_data;
  std::vector<std::uint8_t> raw_data;
  bool external = false;  // data_location EXTERNAL: the values are in another file
};

struct OnnxAttribute {
  std::string name;
  std::int32_t type = 0;
  float f = 0.0F;
  std::int64_t i = 0;
  std::optional<OnnxTensor> t;
};

struct OnnxNode {
  std::string name, op_type, domain;
  std::vector<std::string> inputs, outputs;
  std::vector<OnnxAttribute> attributes;

  const OnnxAttribute* attribute(const std::string& attribute_name) const;
};

// A dimension is a fixed size, or symbolic (dim_param, e.g. the batch) with size -1.
struct OnnxValueInfo {
  std::string name;
  std::int32_t elem_type = 0;
  std::vector<std::int64_t> dims;
  std::vector<std::string> dim_params;  // parallel to dims; empty string where fixed
};

struct OnnxGraph {
  std::string name;
  std::vector<OnnxNode> nodes;
  std::vector<OnnxTensor> initializers;
  std::vector<OnnxValueInfo> inputs, outputs;
};

struct OnnxOpset {
  std::string domain;
  std::int64_t version = 0;
};

struct OnnxModelProto {
  std::int64_t ir_version = 0;
  std::vector<OnnxOpset> opsets;
  std::string producer_name, producer_version;
  OnnxGraph graph;
};

// Throws std::runtime_error "<source>: byte <n>: <what>" on malformed, truncated or non-ONNX
// bytes.
OnnxModelProto decode_onnx_model(std::span<const std::uint8_t> bytes, const std::string& source);

// Tensors are written with their data_type and float_data as raw_data (little-endian float32, as
// torch.onnx.export writes them).
std::vector<std::uint8_t> encode_onnx_model(const OnnxModelProto& model);

// A float tensor's values (raw_data or float_data); throws std::runtime_error naming `user` (the
// node that reads it) if the tensor is not float32, is stored externally, or its value count
// disagrees with its dims.
std::vector<float> onnx_float_values(const OnnxTensor& tensor, const std::string& user);

}  // namespace acas::offline
