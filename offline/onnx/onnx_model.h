// ONNX <-> FloatMlp. Import reads the MLPs that torch.onnx.export and the VNN-COMP benchmarks
// write (and sisl/NNet's nnet2onnx): a chain of Gemm (or MatMul then Add) layers with Relu between
// them, Flatten and Identity anywhere, and Sub/Div input normalization before the first layer.
// Anything else is refused, naming the node. Export writes the network as VNN-COMP's ACAS Xu
// networks are: Gemm and Relu from the normalized inputs to the raw outputs, optionally with the
// normalization in front.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "offline/model/float_mlp.h"
#include "offline/onnx/onnx_proto.h"

namespace acas::offline {

// The FloatMlp the graph computes, with `rule` as its advisory (ONNX does not record one) and
// observation_version 0. Sub/Div fold into the input normalization, whose clamp is left open
// ([lowest, max] float); the output affine is the identity. Throws std::runtime_error
// "<source>: <what>" naming the node, tensor or byte at fault.
FloatMlp import_onnx(const OnnxModelProto& proto, const std::string& source, mlp::OutputRule rule);
FloatMlp import_onnx(std::span<const std::uint8_t> bytes, const std::string& source,
                     mlp::OutputRule rule);
FloatMlp import_onnx(const std::filesystem::path& path, mlp::OutputRule rule);

// Input "input" [batch, inputs] -> output "output" [batch, outputs], the raw network outputs
// (FloatMlp::forward_normalized). With `physical_inputs`, Sub(mean) and Div(range) come first
// and the input is in physical units, without the clamp to [lo, hi] (FloatMlp::forward for
// inputs inside it, before the output affine). ir_version 7, opset 13.
OnnxModelProto onnx_from_mlp(const FloatMlp& model, bool physical_inputs);

// Writes atomically (offline/common/atomic_file.h).
void save_onnx(const FloatMlp& model, bool physical_inputs, const std::filesystem::path& path);

}  // namespace acas::offline
