#include "offline/quantize/fixed_point.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "runtime/core/mlp/model_view.h"

namespace acas::offline {

FixedMultiplier encode_multiplier(double m) {
  if (!std::isfinite(m) || m < 0.0) {
    throw std::invalid_argument("requantization factor " + std::to_string(m) +
                                " is not a finite non-negative number");
  }
  if (m == 0.0) {
    return FixedMultiplier{0, mlp::kMinShift};
  }
  int exponent = 0;
  const double mantissa = std::frexp(m, &exponent);  // m = mantissa * 2^exponent, [0.5, 1)
  auto q = static_cast<std::int64_t>(std::llround(mantissa * double(1LL << 31)));
  if (q == (1LL << 31)) {
    q /= 2;
    ++exponent;
  }
  const int shift = 31 - exponent;
  if (shift > mlp::kMaxShift) {
    // m < 2^-32: acc * m < 2^25 * 2^-32 < 1/2, the output is 0 for every admissible acc.
    return FixedMultiplier{0, mlp::kMinShift};
  }
  if (shift < mlp::kMinShift) {
    throw std::invalid_argument("requantization factor " + std::to_string(m) +
                                " is too large for the runtime (needs m < 2^30)");
  }
  return FixedMultiplier{static_cast<std::int32_t>(q), shift};
}

double decode_multiplier(const FixedMultiplier& fixed) {
  return std::ldexp(static_cast<double>(fixed.multiplier), -fixed.shift);
}

}  // namespace acas::offline
