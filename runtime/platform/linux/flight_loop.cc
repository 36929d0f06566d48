#include "runtime/platform/linux/flight_loop.h"

#include <fcntl.h>
#include <linux/can/error.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "runtime/core/blob/signature.h"
#include "runtime/platform/linux/event_loop.h"
#include "runtime/platform/linux/monotonic_clock.h"

namespace acas::platform {

namespace {

// One log line built without allocating; longer text is cut at the buffer's end.
class LogLine {
 public:
  LogLine& operator<<(const char* text) {
    for (const char* p = text; p != nullptr && *p != '\0' && used_ < buffer_.size() - 1; ++p) {
      buffer_[used_++] = *p;
    }
    return *this;
  }
  LogLine& operator<<(std::uint32_t value) {
    std::array<char, 10> digits{};
    std::size_t n = 0;
    do {
      digits[n++] = static_cast<char>('0' + value % 10);
      value /= 10;
    } while (value != 0 && n < digits.size());
    while (n > 0 && used_ < buffer_.size() - 1) {
      buffer_[used_++] = digits[--n];
    }
    return *this;
  }
  LogLine& hex(std::uint32_t value) {
    constexpr const char* kDigits = "0123456789abcdef";
    for (int shift = 28; shift >= 0 && used_ < buffer_.size() - 1; shift -= 4) {
      buffer_[used_++] = kDigits[(value >> static_cast<unsigned>(shift)) & 0xFU];
    }
    return *this;
  }
  void write(int fd) {
    if (fd < 0) {
      return;
    }
    buffer_[used_++] = '\n';
    // A log that cannot be written must not stop the flight loop: the result is ignored.
    const ssize_t written = ::write(fd, buffer_.data(), used_);
    (void)written;
  }

 private:
  std::array<char, 256> buffer_{};
  std::size_t used_ = 0;
};

enum class FileStatus : std::uint8_t { kOk, kUnreadable, kTooLarge };

// Reads a whole file into `buffer`: its size in `size`, or why not (errno in `error`).
FileStatus read_file(const char* path, std::span<std::uint8_t> buffer, std::size_t& size,
                     int& error) {
  size = 0;
  error = 0;
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    error = errno;
    return FileStatus::kUnreadable;
  }
  FileStatus status = FileStatus::kOk;
  // Each pass reads at least one byte or ends, so buffer.size() + 1 passes are enough.
  for (std::size_t pass = 0; pass <= buffer.size(); ++pass) {
    std::uint8_t extra = 0;
    const bool full = size == buffer.size();
    const ssize_t n =
        full ? ::read(fd, &extra, 1) : ::read(fd, buffer.data() + size, buffer.size() - size);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n < 0) {
      error = errno;
      status = FileStatus::kUnreadable;
      break;
    }
    if (n == 0) {
      break;
    }
    if (full) {
      status = FileStatus::kTooLarge;
      break;
    }
    size += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return status;
}

bool link_lost(TransportStatus status) {
  return status == TransportStatus::kInterfaceDown || status == TransportStatus::kNoSuchInterface ||
         status == TransportStatus::kUnavailable || status == TransportStatus::kNotOpen ||
         status == TransportStatus::kIoError;
}

// What the last load attempt found, so that a retry that finds the same is not logged again.
struct LoadOutcome {
  enum class Kind : std::uint8_t { kNone, kKeyUnreadable, kKeyInvalid, kBlobUnreadable, kLoaded };
  Kind kind = Kind::kNone;
  blob::BlobStatus status = blob::BlobStatus::kOk;
  int error = 0;

  bool operator==(const LoadOutcome&) const = default;
};

class FlightLoop {
 public:
  FlightLoop(FrameTransport& transport, fc::FlightCore& core, const FlightLoopOptions& options)
      : transport_(transport), core_(core), options_(options) {}

  LoopExit run();

 private:
  // Everything before the first wait; false with `failure` set when the loop cannot run.
  bool start(LoopExit& failure);
  void load_blob();
  // One line for an outcome unlike the last: `what` about `path`, then the detail.
  void note_load(const LoadOutcome& outcome, const char* path, const char* what);
  void drain();
  void tick();
  void check_link();
  void lose_link(TransportStatus status);
  void run_cycle();
  void send_all(std::span<const can::Frame> frames);
  void update_health();
  void log_status();
  bool done() const {
    return peer_closed_ || (options_.max_cycles != 0 && cycles_ >= options_.max_cycles);
  }

  FrameTransport& transport_;
  fc::FlightCore& core_;
  const FlightLoopOptions& options_;
  EventLoop events_;
  CycleTimer timer_;
  CycleStopwatch stopwatch_;
  bool link_up_ = false;
  bool watching_ = false;
  bool peer_closed_ = false;
  bool cycle_since_tick_ = false;
  std::uint32_t ticks_ = 0;
  std::uint32_t cycles_ = 0;
  std::uint32_t tx_failures_ = 0;
  std::uint32_t rx_overruns_ = 0;
  LoadOutcome last_load_;
  can::Mode logged_mode_ = can::Mode::kInit;
  can::StatusReason logged_reason_ = can::StatusReason::kStarting;
  blob::BlobStatus logged_blob_ = blob::BlobStatus::kOk;
};

bool FlightLoop::start(LoopExit& failure) {
  if (core_.configure(options_.core) != fc::CoreStatus::kOk) {
    (LogLine() << "acas-fc: core configuration out of range").write(options_.log_fd);
    failure = LoopExit::kBadOptions;
    return false;
  }
  if (events_.open() != EventStatus::kOk) {
    (LogLine() << "acas-fc: event loop: " << events_.os_error().call << ": "
               << events_.os_error().text())
        .write(options_.log_fd);
    failure = LoopExit::kEventLoopFailed;
    return false;
  }
  if (timer_.start(options_.cycle_period_ns) != TimerStatus::kOk ||
      events_.watch(EventSource::kTimer, timer_.fd()) != EventStatus::kOk) {
    (LogLine() << "acas-fc: cycle timer: " << timer_.os_error().call << ": "
               << timer_.os_error().text())
        .write(options_.log_fd);
    failure = LoopExit::kTimerFailed;
    return false;
  }
  (LogLine() << "acas-fc: " << fc::to_string(options_.core.timing) << " mode, kernel "
             << mlp::to_string(options_.kernel->id) << ", cycle "
             << static_cast<std::uint32_t>(options_.cycle_period_ns / 1000000U) << " ms")
      .write(options_.log_fd);
  const TransportStatus link = transport_.check_link();
  link_up_ = link == TransportStatus::kOk;
  if (!link_up_) {
    (LogLine() << "acas-fc: link down: " << to_string(link) << " (" << transport_.os_error().call
               << ": " << transport_.os_error().text() << "); retried every cycle")
        .write(options_.log_fd);
  }
  peer_closed_ = link == TransportStatus::kPeerClosed;
  check_link();
  load_blob();
  update_health();
  return true;
}

LoopExit FlightLoop::run() {
  LoopExit failure = LoopExit::kBadOptions;
  if (!start(failure)) {
    return failure;
  }
  const int wait_ms = options_.stop != nullptr ? 50 : kMaxWaitMs;
  // The flight loop itself runs until it is told to stop; every pass through it is bounded.
  for (;;) {
    if (peer_closed_) {
      (LogLine() << "acas-fc: the peer closed the link").write(options_.log_fd);
      return LoopExit::kPeerClosed;
    }
    if (done()) {
      return LoopExit::kCycleLimit;
    }
    ReadyEvents ready;
    const EventStatus waited = events_.wait(wait_ms, ready);
    if (waited == EventStatus::kOsError) {
      (LogLine() << "acas-fc: event loop: " << events_.os_error().call << ": "
                 << events_.os_error().text())
          .write(options_.log_fd);
      return LoopExit::kEventLoopFailed;
    }
    if (ready.stop_signal != 0) {
      (LogLine() << "acas-fc: stopping on signal " << static_cast<std::uint32_t>(ready.stop_signal))
          .write(options_.log_fd);
      return LoopExit::kStopSignal;
    }
    if (options_.stop != nullptr && options_.stop->load(std::memory_order_relaxed)) {
      return LoopExit::kStopRequested;
    }
    if (ready.transport) {
      drain();
    }
    if (ready.timer && !done()) {
      tick();
    }
  }
}

void FlightLoop::note_load(const LoadOutcome& outcome, const char* path, const char* what) {
  if (outcome == last_load_) {
    return;
  }
  last_load_ = outcome;
  LogLine line;
  line << "acas-fc: " << path << ": " << what;
  if (outcome.kind == LoadOutcome::Kind::kLoaded && outcome.status == blob::BlobStatus::kOk) {
    line.hex(core_.status().blob_id);
  } else if (outcome.kind == LoadOutcome::Kind::kLoaded) {
    line << blob::to_string(outcome.status);
  } else if (outcome.error != 0) {
    line << " (" << std::strerror(outcome.error) << ")";
  }
  line.write(options_.log_fd);
}

void FlightLoop::load_blob() {
  using Kind = LoadOutcome::Kind;
  std::array<std::uint8_t, kMaxKeyFileBytes> key_text{};
  std::size_t size = 0;
  int error = 0;
  if (read_file(options_.pubkey_path, key_text, size, error) != FileStatus::kOk) {
    core_.blob_refused(blob::BlobStatus::kUntrustedKey);
    note_load({Kind::kKeyUnreadable, blob::BlobStatus::kUntrustedKey, error}, options_.pubkey_path,
              "cannot read the public key, no blob is trusted");
    return;
  }
  blob::TrustedKeys trusted;
  const std::span<const char> text(reinterpret_cast<const char*>(key_text.data()), size);
  if (!blob::parse_public_key_hex(text, trusted.keys.data())) {
    core_.blob_refused(blob::BlobStatus::kUntrustedKey);
    note_load({Kind::kKeyInvalid, blob::BlobStatus::kUntrustedKey, 0}, options_.pubkey_path,
              "not a public key (64 hex digits), no blob is trusted");
    return;
  }
  trusted.count = 1;
  const FileStatus read = read_file(options_.blob_path, options_.blob_buffer, size, error);
  if (read == FileStatus::kUnreadable) {
    core_.blob_missing();
    note_load({Kind::kBlobUnreadable, blob::BlobStatus::kOk, error}, options_.blob_path,
              "cannot read the blob; retried");
    return;
  }
  if (read == FileStatus::kTooLarge) {
    // Longer than any blob this unit can hold, so longer than its header can say.
    core_.blob_refused(blob::BlobStatus::kSizeMismatch);
    note_load({Kind::kLoaded, blob::BlobStatus::kSizeMismatch, 0}, options_.blob_path,
              "larger than any blob, rejected: ");
    return;
  }
  const blob::BlobStatus status =
      core_.load_blob(options_.blob_buffer.first(size), trusted, *options_.kernel, options_.arena);
  note_load({Kind::kLoaded, status, 0}, options_.blob_path,
            status == blob::BlobStatus::kOk ? "armed, blob id " : "blob rejected: ");
}

void FlightLoop::lose_link(TransportStatus status) {
  if (status == TransportStatus::kPeerClosed) {
    peer_closed_ = true;
    return;
  }
  if (watching_) {
    (void)events_.watch(EventSource::kTransport, -1);
    watching_ = false;
  }
  if (link_up_) {
    link_up_ = false;
    (LogLine() << "acas-fc: link lost: " << to_string(status) << " (" << transport_.os_error().call
               << ": " << transport_.os_error().text() << ")")
        .write(options_.log_fd);
  }
}

void FlightLoop::check_link() {
  if (link_up_) {
    const TransportStatus status = transport_.check_link();
    if (status != TransportStatus::kOk) {
      lose_link(status);
    }
  } else {
    const TransportStatus status = transport_.reopen();
    if (status == TransportStatus::kOk) {
      link_up_ = true;
      core_.link_restored();
      (LogLine() << "acas-fc: link up").write(options_.log_fd);
    } else {
      lose_link(status);
    }
  }
  // Watched again after a reopen (a new descriptor) or after an I/O error paused it.
  if (link_up_ && !watching_) {
    watching_ = events_.watch(EventSource::kTransport, transport_.fd()) == EventStatus::kOk;
  }
}

void FlightLoop::drain() {
  for (std::size_t n = 0; n < kMaxFramesPerWake && link_up_ && !done(); ++n) {
    can::Frame frame;
    const TransportStatus status = transport_.receive(frame);
    if (status == TransportStatus::kWouldBlock) {
      return;
    }
    if (status == TransportStatus::kOk) {
      if (core_.on_frame(frame) == fc::FrameResult::kRunCycle) {
        run_cycle();
      }
    } else if (status == TransportStatus::kErrorFrame) {
      const CanError& error = transport_.last_error_frame();
      if (error.has(CanErrorClass::kController) &&
          (error.detail[1] & CAN_ERR_CRTL_RX_OVERFLOW) != 0) {
        saturating_increment(rx_overruns_);
      }
    } else if (status != TransportStatus::kDropped) {
      lose_link(status);  // any other failure counts as a lost link: retried on the next tick
    }
  }
}

void FlightLoop::tick() {
  std::uint64_t expirations = 0;
  if (timer_.read(expirations) != TimerStatus::kOk) {
    return;
  }
  ++ticks_;
  check_link();
  if (!core_.armed() && options_.blob_retry_cycles != 0 &&
      ticks_ % options_.blob_retry_cycles == 0) {
    load_blob();
  }
  if (options_.core.timing == fc::TimingMode::kRealtime) {
    run_cycle();
  } else if (!cycle_since_tick_) {
    update_health();
    send_all(core_.heartbeat());
    log_status();
  }
  cycle_since_tick_ = false;
}

void FlightLoop::update_health() {
  const TransportCounters& c = transport_.counters();
  fc::PlatformHealth h;
  h.link_up = link_up_;
  h.cycle_slips = static_cast<std::uint32_t>(std::min<std::uint64_t>(timer_.slipped(), UINT32_MAX));
  h.bus_errors = c.error_frames;
  h.rx_overruns = rx_overruns_;
  h.tx_failures = tx_failures_;
  const std::uint64_t format = std::uint64_t{c.dropped_by(DropReason::kStandardId)} +
                               c.dropped_by(DropReason::kRemote) + c.dropped_by(DropReason::kFd) +
                               c.dropped_by(DropReason::kBadLength);
  h.rejected_format = static_cast<std::uint32_t>(std::min<std::uint64_t>(format, UINT32_MAX));
  h.rejected_unknown_id = c.dropped_by(DropReason::kNotSubscribed);
  core_.set_platform_health(h);
}

void FlightLoop::run_cycle() {
  update_health();
  stopwatch_.start();
  const std::span<const can::Frame> advisory = core_.run_cycle();
  const std::uint32_t compute_us = stopwatch_.stop();
  send_all(advisory);
  send_all(core_.close_cycle(compute_us));
  cycle_since_tick_ = true;
  ++cycles_;
  log_status();
}

void FlightLoop::send_all(std::span<const can::Frame> frames) {
  for (const can::Frame& frame : frames) {
    if (!link_up_) {
      saturating_increment(tx_failures_);
      continue;
    }
    const TransportStatus status = transport_.send(frame);
    if (status != TransportStatus::kOk) {
      saturating_increment(tx_failures_);
    }
    if (link_lost(status) || status == TransportStatus::kPeerClosed) {
      lose_link(status);
    }
  }
}

void FlightLoop::log_status() {
  const can::StatusReport& r = core_.status();
  if (r.mode == logged_mode_ && r.reason == logged_reason_ && r.blob_status == logged_blob_) {
    return;
  }
  logged_mode_ = r.mode;
  logged_reason_ = r.reason;
  logged_blob_ = r.blob_status;
  LogLine line;
  line << "acas-fc: cycle " << r.cycle << ": " << can::to_string(r.mode) << " ("
       << can::to_string(r.reason);
  if (r.reason == can::StatusReason::kBlobRejected) {
    line << ": " << blob::to_string(r.blob_status);
  }
  (line << ")").write(options_.log_fd);
}

bool options_valid(const FlightLoopOptions& o) {
  const auto address = reinterpret_cast<std::uintptr_t>(o.blob_buffer.data());
  return o.blob_path != nullptr && o.pubkey_path != nullptr && o.kernel != nullptr &&
         !o.blob_buffer.empty() && address % 8 == 0 && !o.arena.empty();
}

constexpr std::array kLoopExitNames{ACAS_LOOP_EXITS(ACAS_ENUM_NAME)};

}  // namespace

std::array<CanFilter, can::kFlightInputIds.size()> flight_filters() {
  std::array<CanFilter, can::kFlightInputIds.size()> filters{};
  for (std::size_t i = 0; i < filters.size(); ++i) {
    filters[i] = CanFilter{can::kFlightInputIds[i], can::kMaxExtendedId};
  }
  return filters;
}

const char* to_string(LoopExit exit) {
  return enum_name(kLoopExitNames, exit, "unknown");
}

LoopExit run_flight_loop(FrameTransport& transport, fc::FlightCore& core,
                         const FlightLoopOptions& options) {
  if (!options_valid(options)) {
    return LoopExit::kBadOptions;
  }
  FlightLoop loop(transport, core, options);
  return loop.run();
}

}  // namespace acas::platform
