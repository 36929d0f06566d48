// The check every received frame passes before its content is used, in the contract's order
// (schemas/can.md): the codec's identifier, length, CRC, range, reserved-bit and consistency
// checks, then the rolling counter of its source. A frame that fails either is counted under its
// reason and must be ignored; a frame that fails the codec does not move the counter check, so a
// corrupted frame never costs the next good one.
#pragma once

#include "runtime/core/can/codec.h"
#include "runtime/core/can/counter_check.h"
#include "runtime/core/tracks/frame_counts.h"

namespace acas::tracks {

template <typename Message>
bool accept_frame(const can::Frame& frame, Message& out, can::CounterCheck& check,
                  FrameCounts& counts) {
  Message msg;
  const can::CodecStatus status = can::decode(frame, msg);
  if (status != can::CodecStatus::kOk) {
    counts.count(can::frame_counter_for(status));
    return false;
  }
  if (check.check(msg.counter) != can::CounterStatus::kOk) {
    counts.count(can::FrameCounter::kRejectedCounter);
    return false;
  }
  out = msg;
  return true;
}

}  // namespace acas::tracks
