#include "tools/harness/loop_driver.h"

#include <poll.h>

#include "runtime/core/can/codec.h"

namespace acas::harness {

LoopDriver::~LoopDriver() {
  if (thread_.joinable()) {
    stop();
  }
}

bool LoopDriver::start(fc::FlightCore& core, const platform::FlightLoopOptions& options) {
  const auto filters = platform::flight_filters();
  if (platform::UnixTransport::make_pair(bus_, {&platform::kAnyFrame, 1}, unit_, filters) !=
      platform::TransportStatus::kOk) {
    return false;
  }
  thread_ = std::thread(
      [this, &core, &options] { exit_ = platform::run_flight_loop(unit_, core, options); });
  return true;
}

bool LoopDriver::wait_for(short events, int timeout_ms) const {
  pollfd p{bus_.fd(), events, 0};
  return ::poll(&p, 1, timeout_ms) > 0;
}

bool LoopDriver::send(const can::Frame& frame, int timeout_ms) {
  for (;;) {
    const platform::TransportStatus status = bus_.send(frame);
    if (status == platform::TransportStatus::kOk) {
      return true;
    }
    if (status != platform::TransportStatus::kWouldBlock || !wait_for(POLLOUT, timeout_ms)) {
      return false;
    }
  }
}

std::size_t LoopDriver::receive_answer(std::span<can::Frame> out, int timeout_ms) {
  std::size_t n = 0;
  while (n < out.size()) {
    const platform::TransportStatus status = bus_.receive(out[n]);
    if (status == platform::TransportStatus::kWouldBlock) {
      if (!wait_for(POLLIN, timeout_ms)) {
        return 0;
      }
      continue;
    }
    if (status != platform::TransportStatus::kOk) {
      return 0;
    }
    const can::Frame& frame = out[n++];
    can::StatusMsg page;
    if (can::classify(frame.id) == can::MessageKind::kStatus &&
        can::decode(frame, page) == can::CodecStatus::kOk &&
        page.page == can::kStatusPageCount - 1) {
      return n;
    }
  }
  return n;
}

std::size_t LoopDriver::receive_cycle_answer(std::span<can::Frame> out, std::uint32_t cycle,
                                             std::uint32_t& heartbeats, int timeout_ms) {
  for (;;) {
    const std::size_t n = receive_answer(out, timeout_ms);
    bool advised = false;
    can::StatusMsg page;
    page.report.cycle = ~cycle;  // an answer without the cycle's page is not the cycle's answer
    for (std::size_t i = 0; i < n; ++i) {
      const can::MessageKind kind = can::classify(out[i].id);
      advised = advised || kind == can::MessageKind::kAdvisory;
      if (kind == can::MessageKind::kStatus) {
        (void)can::decode(out[i], page);
      }
    }
    if (n == 0 || advised || page.report.cycle == cycle) {
      return n;
    }
    ++heartbeats;
  }
}

platform::LoopExit LoopDriver::stop() {
  bus_.close();
  return join();
}

platform::LoopExit LoopDriver::join() {
  if (thread_.joinable()) {
    thread_.join();
  }
  return exit_;
}

}  // namespace acas::harness
