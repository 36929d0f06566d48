#include "tools/stream/log_replay.h"

#include <stdexcept>
#include <string>
#include <thread>

namespace acas::offline {

namespace {

using Clock = std::chrono::steady_clock;

std::chrono::microseconds timestamp(const LogEntry& e) {
  return std::chrono::seconds(e.seconds) + std::chrono::microseconds(e.micros);
}

void send(platform::FrameTransport& transport, const LogEntry& entry, std::size_t index,
          const ReplayOptions& options) {
  const Clock::time_point give_up = Clock::now() + options.send_timeout;
  for (;;) {
    const platform::TransportStatus status = transport.send(entry.frame);
    if (status == platform::TransportStatus::kOk) {
      return;
    }
    if (status != platform::TransportStatus::kWouldBlock || Clock::now() >= give_up) {
      throw std::runtime_error("replay: frame " + std::to_string(index + 1) + " (" +
                               format_candump_line(entry).substr(0, 60) +
                               "): " + to_string(status));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace

ReplayReport replay_log(platform::FrameTransport& transport, const CandumpLog& log,
                        const ReplayOptions& options) {
  ReplayReport report;
  const Clock::time_point start = Clock::now();
  const std::chrono::microseconds first =
      log.entries.empty() ? std::chrono::microseconds(0) : timestamp(log.entries.front());
  for (std::size_t i = 0; i < log.entries.size(); ++i) {
    const LogEntry& entry = log.entries[i];
    if (entry.kind == LogFrameKind::kStandard) {
      ++report.skipped_standard;
      continue;
    }
    if (entry.kind == LogFrameKind::kError) {
      ++report.skipped_error;
      continue;
    }
    // A timestamp earlier than the first (a log concatenated from two runs) is sent at once.
    if (!options.fast && timestamp(entry) > first) {
      std::this_thread::sleep_until(start + (timestamp(entry) - first));
    }
    send(transport, entry, i, options);
    ++report.sent;
  }
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace acas::offline
