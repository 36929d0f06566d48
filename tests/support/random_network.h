// Random int8 networks for kernel, engine, allocation and benchmark runs.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "offline/quantize/quantized_model.h"

namespace acas::testing {

enum class Values {
  kTypical,     // uniform weights and inputs, multipliers that keep most outputs inside [0, 255]
  kSaturating,  // extreme weights, biases and multipliers: outputs pinned at 0 and 255
};

// dims: input width, then each layer's outputs (so dims.size() - 1 layers).
offline::QuantizedModel random_network(const std::vector<std::uint16_t>& dims, std::uint64_t seed,
                                       Values values = Values::kTypical);

// batch x width input bytes: int8 in [-127, 127] as the first layer reads them, or (hidden)
// uint8 in [0, 255] as every later layer reads them (runtime/core/mlp/kernel.h).
std::vector<std::uint8_t> random_inputs(std::size_t batch, std::size_t width, std::uint64_t seed,
                                        bool hidden = false, Values values = Values::kTypical);

}  // namespace acas::testing
