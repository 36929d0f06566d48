// Per-cycle compute time for the status frame (last and maximum cycle time, microseconds), from
// CLOCK_MONOTONIC so that a wall-clock step never shows as a long or negative cycle.
#pragma once

#include <cstdint>

namespace acas::platform {

// Microseconds since an arbitrary fixed point. clock_gettime(CLOCK_MONOTONIC) can fail only for a
// bad clock id or pointer (POSIX: EINVAL, EFAULT), neither possible here, so there is no status.
std::uint64_t monotonic_us();

// Times one cycle at a time: start() when the cycle's work begins, stop() when it ends.
class CycleStopwatch {
 public:
  void start() { started_us_ = monotonic_us(); }
  // Records the cycle since start() (saturated to 32 bits, over an hour) and returns it.
  std::uint32_t stop();
  void reset() { *this = CycleStopwatch{}; }

  std::uint32_t last_us() const { return last_us_; }
  std::uint32_t max_us() const { return max_us_; }
  std::uint32_t cycles() const { return cycles_; }

 private:
  std::uint64_t started_us_ = 0;
  std::uint32_t last_us_ = 0;
  std::uint32_t max_us_ = 0;
  std::uint32_t cycles_ = 0;
};

}  // namespace acas::platform
