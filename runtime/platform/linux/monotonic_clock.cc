#include "runtime/platform/linux/monotonic_clock.h"

#include <time.h>

#include <algorithm>

#include "runtime/platform/linux/saturating_count.h"

namespace acas::platform {

std::uint64_t monotonic_us() {
  timespec now{};
  (void)clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::uint64_t>(now.tv_sec) * 1'000'000U +
         static_cast<std::uint64_t>(now.tv_nsec) / 1'000U;
}

std::uint32_t CycleStopwatch::stop() {
  const std::uint64_t now = monotonic_us();
  const std::uint64_t elapsed = now >= started_us_ ? now - started_us_ : 0;
  last_us_ = static_cast<std::uint32_t>(std::min<std::uint64_t>(elapsed, UINT32_MAX));
  max_us_ = std::max(max_us_, last_us_);
  saturating_increment(cycles_);
  return last_us_;
}

}  // namespace acas::platform
