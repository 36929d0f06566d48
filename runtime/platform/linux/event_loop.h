// The flight binary's one blocking point: epoll over a fixed set of descriptors, the cycle timer,
// the transport, and a signalfd for SIGINT / SIGTERM so that a stop request is an event handled
// between cycles (never a handler interrupting one). Waits are bounded; nothing allocates.
#pragma once

#include <signal.h>

#include <array>
#include <cstddef>
#include <cstdint>

#include "runtime/platform/linux/enum_list.h"
#include "runtime/platform/linux/os_error.h"

namespace acas::platform {

enum class EventSource : std::uint8_t { kTimer, kTransport };
inline constexpr std::size_t kEventSourceCount = 2;

// The longest wait(): a loop that must heartbeat at 1 Hz never sleeps for long.
inline constexpr int kMaxWaitMs = 10'000;

struct ReadyEvents {
  bool timer = false;
  bool transport = false;  // readable, or an error or hang-up that receive() will report
  int stop_signal = 0;     // SIGINT or SIGTERM when a stop was requested, else 0

  bool any() const { return timer || transport || stop_signal != 0; }
};

// EventStatus's enumerators and printable names, one list (enum_list.h).
#define ACAS_EVENT_STATUSES(X)                                            \
  /* something is ready */                                                \
  X(kOk, "ok")                                                            \
  /* nothing became ready within the wait */                              \
  X(kTimedOut, "timed out")                                               \
  /* another signal interrupted the wait: nothing is ready, wait again */ \
  X(kInterrupted, "interrupted")                                          \
  /* wait longer than kMaxWaitMs or negative */                           \
  X(kBadArgument, "bad argument")                                         \
  X(kNotOpen, "event loop not open")                                      \
  /* see os_error() */                                                    \
  X(kOsError, "event loop system call failed")

enum class EventStatus : std::uint8_t { ACAS_EVENT_STATUSES(ACAS_ENUMERATOR) };

const char* to_string(EventStatus status);

class EventLoop {
 public:
  EventLoop() = default;
  EventLoop(const EventLoop&) = delete;
  EventLoop& operator=(const EventLoop&) = delete;
  EventLoop(EventLoop&&) = delete;
  EventLoop& operator=(EventLoop&&) = delete;
  ~EventLoop();

  // Blocks SIGINT and SIGTERM in the calling thread (call it before starting threads, which
  // inherit the mask) and makes the epoll set with a signalfd for them.
  EventStatus open();
  // Watches `fd` for `source` in place of what was watched for it before; -1 stops watching.
  // A transport's descriptor changes when it reopens, so watch it again after each reopen.
  EventStatus watch(EventSource source, int fd);
  // Waits up to timeout_ms (0 polls) and says what is ready; a stop signal is consumed here.
  EventStatus wait(int timeout_ms, ReadyEvents& ready);
  // Closes the descriptors and restores the signal mask open() found.
  void close();

  const OsError& os_error() const { return os_error_; }

 private:
  EventStatus fail(const char* call, int error);
  int read_stop_signal();
  bool watched_elsewhere(std::size_t source, int fd) const;

  int epoll_fd_ = -1;
  int signal_fd_ = -1;
  std::array<int, kEventSourceCount> watched_{-1, -1};
  sigset_t previous_mask_{};
  bool mask_changed_ = false;
  OsError os_error_;
};

}  // namespace acas::platform
