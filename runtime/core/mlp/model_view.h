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

// The arithmetic of the whole network (schemas/blob.md, "Arithmetic").
// - kInt8: int8 weights, int8 first-layer inputs, uint8 hidden activations.
// - kInt16: int16 weights and activations (first-layer inputs in [-32767, 32767], hidden
//   activations in [0, 32767]), int32 accumulators kept exact by a per-row bound
//   (row_accumulator_bound) that the engine checks before it will run a layer. It costs twice the
//   weight bytes and buys about 8 more bits in every product (docs/performance.md).
enum class Precision : std::uint8_t { kInt8 = 0, kInt16 = 1 };

// Fixed-point limits that every kernel relies on to stay exact in its integer types (see
// requantize.h for the arithmetic): |w| <= 127 so that a pair of products of a weight and an
// input byte (offset to [-128, 127] where a kernel needs signed bytes) fits in int16, and
// |bias| <= 2^24 so that accumulators stay below 2^26 and acc * multiplier + rounding fits int64.
inline constexpr std::int32_t kMaxAbsWeight = 127;
inline constexpr std::int32_t kMaxAbsBias = 1 << 24;
// kInt16: weights and inputs never -32768 (so a pair of products, as vpmaddwd forms it, cannot
// overflow), hidden activations saturate at 32767, and every row keeps its worst-case partial sum
// within int32 (row_accumulator_bound).
inline constexpr std::int32_t kMaxAbsWeight16 = 32767;
inline constexpr std::int32_t kMaxAbsBias16 = 1 << 30;  // the row bound is the binding limit
inline constexpr std::int32_t kMaxActivation16 = 32767;
inline constexpr std::int32_t kMinShift = 1;
inline constexpr std::int32_t kMaxShift = 62;

// One fully connected layer. Weights are row-major: row o holds the `inputs` weights of output o.
struct LayerView {
  std::uint16_t inputs = 0;
  std::uint16_t outputs = 0;
  const std::int8_t* weights = nullptr;     // kInt8: outputs x inputs, each in [-127, 127]
  const std::int16_t* weights16 = nullptr;  // kInt16: outputs x inputs, in [-32767, 32767]
  const std::int32_t* bias = nullptr;       // outputs, at scale weight_scale[o] * input_scale
  // Hidden layers: y = relu(round(acc * multiplier[o] / 2^shift[o])) saturated to [0, 255]
  // (kInt16: [0, 32767]).
  const std::int32_t* multiplier = nullptr;  // outputs, >= 0
  const std::int32_t* shift = nullptr;       // outputs, in [kMinShift, kMaxShift]
  // Output layer: q = float(acc) * out_scale[o] + out_offset[o].
  const float* out_scale = nullptr;
  const float* out_offset = nullptr;
};

// Physical input -> int8: x_q = sat127(round_half_away(((clamp(x, lo, hi) - mean) / range) /
// scale)); kInt16 saturates at 32767 instead.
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
  Precision precision = Precision::kInt8;
};

// kInt16: the largest magnitude any partial sum of row o can reach, bias included, for any input
// the layer can be given: inputs in [-32767, 32767] (first layer) make it |b| + 32767 * sum |w|;
// ReLU outputs in [0, 32767] make it |b| + 32767 * max(sum of positive w, sum of negative |w|).
// Every kernel forms the row's sum from subsets of its products, so a bound <= 2^31 - 1 keeps
// every intermediate exact in int32 on every ISA. Computed in int64 (512 * 32767^2 < 2^40).
inline std::int64_t row_accumulator_bound(const LayerView& layer, std::size_t o,
                                          bool signed_inputs) {
  std::int64_t positive = 0;
  std::int64_t negative = 0;
  for (std::size_t i = 0; i < layer.inputs; ++i) {
    const std::int64_t w = layer.weights16[o * layer.inputs + i];
    positive += w > 0 ? w : 0;
    negative += w < 0 ? -w : 0;
  }
  const std::int64_t bias = layer.bias[o] < 0 ? -std::int64_t{layer.bias[o]} : layer.bias[o];
  const std::int64_t spread =
      signed_inputs ? positive + negative : (positive > negative ? positive : negative);
  return bias + spread * kMaxActivation16;
}
inline constexpr std::int64_t kMaxAccumulator = 2147483647;

inline constexpr std::int32_t max_abs_bias(Precision precision) {
  return precision == Precision::kInt16 ? kMaxAbsBias16 : kMaxAbsBias;
}
inline constexpr std::int32_t max_abs_weight(Precision precision) {
  return precision == Precision::kInt16 ? kMaxAbsWeight16 : kMaxAbsWeight;
}

}  // namespace acas::mlp
