#include "tools/harness/input_sender.h"

#include "runtime/core/can/codec.h"

namespace acas::harness {

namespace {

std::uint8_t take(std::uint8_t& counter) {
  const std::uint8_t now = counter;
  counter = static_cast<std::uint8_t>((counter + 1U) % can::kCounterModulo);
  return now;
}

}  // namespace

template <typename Message>
can::Frame InputSender::encoded(const Message& msg) {
  can::Frame frame;
  if (can::encode(msg, frame) != can::CodecStatus::kOk) {
    ++encode_failures_;
  }
  return frame;
}

can::Frame InputSender::ownship(const obs::OwnshipState& state, bool nav_valid) {
  const obs::OwnshipState bus = obs::to_bus(state);
  return encoded(
      can::OwnshipStateMsg{take(ownship_), nav_valid, bus.vel_north, bus.vel_east, bus.vel_up});
}

std::array<can::Frame, 3> InputSender::track(std::uint8_t id, std::uint8_t sequence,
                                             const obs::IntruderTrack& track) {
  const obs::IntruderTrack t = obs::to_bus(track);
  return {encoded(can::IntruderHposMsg{take(parts_[0]), sequence, id, t.rel_north, t.rel_east}),
          encoded(can::IntruderHvelMsg{take(parts_[1]), sequence, id, t.vel_north, t.vel_east}),
          encoded(can::IntruderVertMsg{take(parts_[2]), sequence, id, t.rel_up, t.vel_up})};
}

can::Frame InputSender::sync(std::uint32_t cycle, bool reset) {
  return encoded(can::SyncMsg{take(sync_), reset, cycle});
}

}  // namespace acas::harness
