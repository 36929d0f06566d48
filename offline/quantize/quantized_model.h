// An int8 (or int16, Precision::kInt16) network owned in memory: what post-training quantization
// produces, what the blob writer serialises, and (through view()) what the runtime engine consumes
// directly.
#pragma once

#include <cstdint>
#include <vector>

#include "runtime/core/mlp/model_view.h"

namespace acas::offline {

struct QuantizedLayer {
  std::uint16_t inputs = 0;
  std::uint16_t outputs = 0;
  std::vector<std::int8_t> weights;     // Precision::kInt8: outputs x inputs, row-major
  std::vector<std::int16_t> weights16;  // Precision::kInt16: outputs x inputs, row-major
  std::vector<std::int32_t> bias;
  std::vector<std::int32_t> multiplier;  // hidden layers only
  std::vector<std::int32_t> shift;       // hidden layers only
  std::vector<float> out_scale;          // output layer only
  std::vector<float> out_offset;         // output layer only
};

struct QuantizedModel {
  std::vector<float> input_lo, input_hi, input_mean, input_range;
  float input_scale = 1.0F;
  std::vector<QuantizedLayer> layers;
  mlp::OutputRule rule = mlp::OutputRule::kArgMax;
  mlp::Precision precision = mlp::Precision::kInt8;
  std::uint16_t observation_version = 0;

  std::uint16_t input_dim() const { return layers.empty() ? 0 : layers.front().inputs; }
  std::uint16_t output_dim() const { return layers.empty() ? 0 : layers.back().outputs; }

  // A view into this model's vectors; valid while the model is alive and unchanged.
  mlp::ModelView view() const;
};

}  // namespace acas::offline
