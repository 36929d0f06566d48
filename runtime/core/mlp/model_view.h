// A quantized MLP as the engine consumes it: non-owning views of tensors that live elsewhere (in
// a verified weight blob, or in an offline QuantizedModel). The engine copies what it needs into
// its arena at init, so a view only has to outlive Engine::init.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "runtime/core/config/capacities.h"

namespace acas::mlp {

// How the advisory is read from the outputs: the DQN emits Q-values (best = largest), the public
// ACAS Xu networks emit costs (best = smallest).
enum class OutputRule : std::uint8_t { kArgMax = 0, kArgMin = 1 };

// Fixed-point limits that every kernel relies on to stay exact in its integer types (see
// requantize.h for the arithmetic): |w| <= 127 so that a pair of products of a weight and an
// input byte (offset to [-128, 127] where a kernel needs signed bytes) fits in int16, and
// |bias| <= 2^24 so that accumulators stay below 2^26 and acc * multiplier + rounding fits int64.
inline constexpr std::int32_t kMaxAbsWeight = 127;
inline constexpr std::int32_t kMaxAbsBias = 1 << 24;
inline constexpr std::int32_t kMinShift = 1;
inline constexpr std::int32_t kMaxShift = 62;

// One fully connected layer. Weights are row-major: row o holds the `inputs` weights of output o.
struct LayerView {
  std::uint16_t inputs = 0;
  std::uint16_t outputs = 0;
  const std::int8_t* weights = nullptr;  // outputs x inputs, each in [-127, 127]
  const std::int32_t* bias = nullptr;    // outputs, at scale weight_scale[o] * input_scale
  // Hidden layers: y = relu(round(acc * multiplier[o] / 2^shift[o])) saturated to [0, 255].
  const std::int32_t* multiplier = nullptr;  // outputs, >= 0
  const std::int32_t* shift = nullptr;       // outputs, in [kMinShift, kMaxShift]
  // Output layer: q = float(acc) * out_scale[o] + out_offset[o].
  const float* out_scale = nullptr;
  const float* out_offset = nullptr;
};

// Physical input -> int8: x_q = sat127(round_half_away(((clamp(x, lo, hi) - mean) / range) /
// scale)).
struct InputView {
  const float* lo = nullptr;
  const float* hi = nullptr;
  const float* mean = nullptr;
  const float* range = nullptr;
  float scale = 0.0F;
};

struct ModelView {
  std::uint16_t num_layers = 0;
  InputView input;
  std::array<LayerView, config::kMaxLayers> layers{};
  OutputRule rule = OutputRule::kArgMax;
};

}  // namespace acas::mlp
