// Fixed-point arithmetic shared by every kernel. The scalar functions here are the definition;
// vector kernels must produce exactly what they produce.
//
// Requantization: y = relu(acc * multiplier / 2^shift), rounded half away from zero, saturated to
// [0, 255] (hidden activations are uint8: a ReLU output has no sign to spend a bit on). Every
// hidden layer has a fused ReLU, so a negative accumulator always yields 0 and the
// rounding of negative values never matters; for positive values "half away from zero" is "add
// 2^(shift-1), shift right". With |acc| < 2^26 (see kMaxAbsBias) and multiplier < 2^31 the
// product and the rounding term stay below 2^62, so int64 never overflows.
#pragma once

#include <cstdint>

#include "runtime/core/mlp/model_view.h"

namespace acas::mlp {

inline constexpr std::int32_t kMaxActivation = 255;

inline std::uint8_t requantize_relu(std::int32_t acc, std::int32_t multiplier, std::int32_t shift) {
  if (acc <= 0) {
    return 0;
  }
  const std::int64_t product = static_cast<std::int64_t>(acc) * multiplier;
  const std::int64_t rounded = (product + (std::int64_t{1} << (shift - 1))) >> shift;
  return rounded > kMaxActivation ? std::uint8_t{kMaxActivation}
                                  : static_cast<std::uint8_t>(rounded);
}

// The kInt16 hidden layer (model_view.h): the same rounding, saturated to [0, 32767]. The engine
// has checked |acc| < 2^31 and multiplier < 2^31, so product + rounding stays below 2^63.
inline std::int16_t requantize_relu16(std::int32_t acc, std::int32_t multiplier,
                                      std::int32_t shift) {
  if (acc <= 0) {
    return 0;
  }
  const std::int64_t product = static_cast<std::int64_t>(acc) * multiplier;
  const std::int64_t rounded = (product + (std::int64_t{1} << (shift - 1))) >> shift;
  return rounded > kMaxActivation16 ? std::int16_t{kMaxActivation16}
                                    : static_cast<std::int16_t>(rounded);
}

}  // namespace acas::mlp
