// The receiver's rejection counts, one per can::FrameCounter (the STATUS pages 4..7). Each
// saturates at the 16 bits the status frame carries: a flooded bus must never make a count read
// small again.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "runtime/core/can/messages.h"

namespace acas::tracks {

using FrameCountArray = std::array<std::uint16_t, can::kFrameCounterCount>;

// a + b, saturated at the 16 bits of a status counter.
constexpr std::uint16_t saturating_add16(std::uint32_t a, std::uint32_t b) {
  const std::uint32_t limit = UINT16_MAX;
  return static_cast<std::uint16_t>(a >= limit || b >= limit - a ? limit : a + b);
}

class FrameCounts {
 public:
  void count(can::FrameCounter counter, std::uint32_t frames = 1) {
    std::uint16_t& c = counts_[index(counter)];
    c = saturating_add16(c, frames);
  }
  std::uint16_t get(can::FrameCounter counter) const { return counts_[index(counter)]; }
  const FrameCountArray& all() const { return counts_; }
  void reset() { counts_.fill(0); }

 private:
  static std::size_t index(can::FrameCounter counter) { return static_cast<std::size_t>(counter); }

  FrameCountArray counts_{};
};

}  // namespace acas::tracks
