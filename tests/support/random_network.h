// Random int8 networks for kernel, engine, allocation and benchmark runs.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "offline/quantize/quantized_model.h"

namespace acas::testing {

enum class Values {
  kTypical,     // uniform weights and inputs, multipliers that keep most outputs inside [0, 127]
  kSaturating,  // extreme weights, biases and multipliers: outputs pinned at 0 and 127
};

// dims: input width, then each layer's outputs (so dims.size() - 1 layers).
offline::QuantizedModel random_network(const std::vector<std::uint16_t>& dims, std::uint64_t seed,
                                       Values values = Values::kTypical);

// batch x width int8 inputs in [-127, 127] (or [0, 127] when nonnegative).
std::vector<std::int8_t> random_inputs(std::size_t batch, std::size_t width, std::uint64_t seed,
                                       bool nonnegative = false, Values values = Values::kTypical);

}  // namespace acas::testing
