// The senders on the flight computer's bus (NAV, SURV, SIM) as tests and benchmarks need them:
// every input message of schemas/acas.dbc encoded by the codec, each with its own rolling counter.
#pragma once

#include <array>
#include <cstdint>

#include "runtime/core/can/frame.h"
#include "runtime/core/obs/observation.h"

namespace acas::harness {

class InputSender {
 public:
  // Values are rounded to bus resolution first, as a real sender's would be.
  can::Frame ownship(const obs::OwnshipState& state, bool nav_valid = true);
  // The three parts of one update of track `id`: INTRUDER_HPOS, HVEL, VERT.
  std::array<can::Frame, 3> track(std::uint8_t id, std::uint8_t sequence,
                                  const obs::IntruderTrack& track);
  can::Frame sync(std::uint32_t cycle, bool reset = false);

  // Messages the codec refused (values out of the DBC's ranges): a test's own mistake.
  std::uint32_t encode_failures() const { return encode_failures_; }

 private:
  template <typename Message>
  can::Frame encoded(const Message& msg);

  std::uint8_t ownship_ = 0;
  std::array<std::uint8_t, 3> parts_{};
  std::uint8_t sync_ = 0;
  std::uint32_t encode_failures_ = 0;
};

}  // namespace acas::harness
