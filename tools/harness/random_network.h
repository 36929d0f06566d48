// Random int8 and int16 networks for kernel, engine, allocation and benchmark runs.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "offline/quantize/quantized_model.h"

namespace acas::harness {

enum class Values {
  kTypical,     // uniform weights and inputs, multipliers that keep most outputs inside [0, 255]
  kSaturating,  // extreme weights, biases and multipliers: outputs pinned at 0 and 255
};

// dims: input width, then each layer's outputs (so dims.size() - 1 layers).
offline::QuantizedModel random_network(const std::vector<std::uint16_t>& dims, std::uint64_t seed,
                                       Values values = Values::kTypical);

// The same for Precision::kInt16. Each row's weights are drawn within the largest magnitude that
// keeps its row_accumulator_bound inside int32 (kSaturating: at that magnitude, so the bound is
// met within a few units), so every network is one the engine accepts.
offline::QuantizedModel random_network16(const std::vector<std::uint16_t>& dims, std::uint64_t seed,
                                         Values values = Values::kTypical);

// batch x width input bytes: int8 in [-127, 127] as the first layer reads them, or (hidden)
// uint8 in [0, 255] as every later layer reads them (runtime/core/mlp/kernel.h).
std::vector<std::uint8_t> random_inputs(std::size_t batch, std::size_t width, std::uint64_t seed,
                                        bool hidden = false, Values values = Values::kTypical);

// batch x width int16 inputs: [-32767, 32767] for the first layer, [0, 32767] (hidden).
std::vector<std::int16_t> random_inputs16(std::size_t batch, std::size_t width, std::uint64_t seed,
                                          bool hidden = false, Values values = Values::kTypical);

}  // namespace acas::harness
