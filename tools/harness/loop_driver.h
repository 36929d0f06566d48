// The other end of the bus for in-process runs of the real flight loop: a UnixTransport pair, the
// loop (run_flight_loop) in its own thread on one end, the test or benchmark on the other. Nothing
// here allocates after start(), so the no-allocation test can drive it too.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <thread>

#include "runtime/core/fc/flight_core.h"
#include "runtime/platform/linux/flight_loop.h"
#include "runtime/platform/linux/unix_transport.h"

namespace acas::harness {

// Frames one answer holds at most: ADVISORY, nine QVALUES, eight STATUS pages.
inline constexpr std::size_t kMaxAnswerFrames = fc::kMaxAdvisoryFrames + fc::kStatusFrames;

class LoopDriver {
 public:
  LoopDriver() = default;
  LoopDriver(const LoopDriver&) = delete;
  LoopDriver& operator=(const LoopDriver&) = delete;
  ~LoopDriver();

  // Connects the pair (the loop's end with the flight computer's receive filters) and starts the
  // loop; core and options must outlive stop().
  bool start(fc::FlightCore& core, const platform::FlightLoopOptions& options);
  // Sends one frame, waiting while the socket queue is full; false after timeout_ms.
  bool send(const can::Frame& frame, int timeout_ms = 10000);
  // Receives frames into `out` until a STATUS page 7 ends an answer (or `out` is full); the
  // number received, 0 after timeout_ms without a complete answer.
  std::size_t receive_answer(std::span<can::Frame> out, int timeout_ms = 10000);
  // The answer to SYNC `cycle`. In sync mode the loop sends a heartbeat (STATUS alone, carrying
  // the last cycle answered) on any timer tick that saw no SYNC, so a driver that stalls longer
  // than a cycle period (a loaded machine, a slow file write) finds heartbeats queued before its
  // answer; they are passed over and counted in `heartbeats`. An answer with an ADVISORY, or
  // whose STATUS carries `cycle`, ends the wait, so a wrong cycle number still reaches the caller.
  std::size_t receive_cycle_answer(std::span<can::Frame> out, std::uint32_t cycle,
                                   std::uint32_t& heartbeats, int timeout_ms = 10000);
  // Closes the bus end, so the loop returns (kPeerClosed), and waits for it.
  platform::LoopExit stop();
  // Waits for a loop that returns by itself (stop request, cycle limit).
  platform::LoopExit join();

 private:
  bool wait_for(short events, int timeout_ms) const;

  platform::UnixTransport bus_;
  platform::UnixTransport unit_;
  std::thread thread_;
  platform::LoopExit exit_ = platform::LoopExit::kBadOptions;
};

}  // namespace acas::harness
