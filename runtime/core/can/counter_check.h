// The receiver's side of the rolling counter: one CounterCheck per source (per identifier and
// sender), holding the counter it expects next. The first frame, or the first after reset() (the
// source fell silent, the link came back), is accepted as it comes. A repeated counter (the same
// frame again, or a sender stuck) and a skipped one (frames lost in between) are reported; the
// receiver drops such a frame and counts it. After a skip the check follows the new counter, so
// the next frame in sequence is accepted again.
#pragma once

#include <cstdint>

#include "runtime/core/can/messages.h"

namespace acas::can {

enum class CounterStatus : std::uint8_t {
  kOk,
  kRepeated,  // the counter of the last accepted frame
  kSkipped,   // neither the expected counter nor a repeat
  kInvalid,   // not a 4-bit counter (decode() never returns one)
};
const char* to_string(CounterStatus status);

class CounterCheck {
 public:
  CounterStatus check(std::uint8_t counter) {
    if (counter >= kCounterModulo) {
      return CounterStatus::kInvalid;
    }
    const bool first = !primed_;
    const std::uint8_t expected = expected_;
    primed_ = true;
    if (first || counter == expected) {
      expected_ = next(counter);
      return CounterStatus::kOk;
    }
    if (next(counter) == expected) {
      return CounterStatus::kRepeated;
    }
    expected_ = next(counter);
    return CounterStatus::kSkipped;
  }

  void reset() { primed_ = false; }
  bool primed() const { return primed_; }

 private:
  static std::uint8_t next(std::uint8_t counter) {
    return static_cast<std::uint8_t>((counter + 1U) % kCounterModulo);
  }

  bool primed_ = false;
  std::uint8_t expected_ = 0;
};

}  // namespace acas::can
