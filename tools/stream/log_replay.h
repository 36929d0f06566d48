// Plays a candump log (candump_log.h) onto a transport, as canplayer does: every 29-bit data
// frame, in order, paced by the log's timestamps (or as fast as the transport takes them).
// Frames the flight code's transports cannot send (11-bit identifiers, error frames) are skipped
// and counted, like the remote and CAN FD lines the reader already skipped.
#pragma once

#include <chrono>
#include <cstddef>

#include "runtime/platform/linux/frame_transport.h"
#include "tools/stream/candump_log.h"

namespace acas::offline {

struct ReplayOptions {
  bool fast = false;  // ignore the timestamps
  // The longest a full send queue is waited out before the replay fails.
  std::chrono::milliseconds send_timeout{1000};
};

struct ReplayReport {
  std::size_t sent = 0;
  std::size_t skipped_standard = 0;
  std::size_t skipped_error = 0;
  double seconds = 0.0;  // wall time of the replay
};

// Throws std::runtime_error naming the entry (its number and line) when a frame cannot be sent.
ReplayReport replay_log(platform::FrameTransport& transport, const CandumpLog& log,
                        const ReplayOptions& options);

}  // namespace acas::offline
