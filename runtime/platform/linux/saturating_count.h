// Counters the platform reports (frames, errors, cycles) stop at their maximum instead of wrapping:
// a flooded bus or a long flight must never make a count read small again.
#pragma once

#include <cstdint>

namespace acas::platform {

inline void saturating_increment(std::uint32_t& counter) {
  counter += counter == UINT32_MAX ? 0U : 1U;
}

}  // namespace acas::platform
