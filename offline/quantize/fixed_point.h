// The one encoding of a real requantization factor as the runtime's (multiplier, shift) pair
// (see runtime/core/mlp/requantize.h): m ~= multiplier * 2^-shift, multiplier in [2^30, 2^31),
// shift in [kMinShift, kMaxShift]; multiplier 0 (a dead channel) when m is 0 or so small that
// every accumulator the runtime admits (|acc| < 2^25) would round to 0 anyway.
#pragma once

#include <cstdint>

namespace acas::offline {

struct FixedMultiplier {
  std::int32_t multiplier = 0;
  std::int32_t shift = 1;
};

// Throws std::invalid_argument for a negative or non-finite m, or m >= 2^30 (shift below 1).
FixedMultiplier encode_multiplier(double m);

// multiplier * 2^-shift, the factor actually applied.
double decode_multiplier(const FixedMultiplier& fixed);

}  // namespace acas::offline
