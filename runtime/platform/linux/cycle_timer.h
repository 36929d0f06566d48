// The cycle clock: a periodic timerfd on CLOCK_MONOTONIC (immune to wall-clock steps), 1 s in
// flight. Reading it tells how many periods have expired since the last read; more than one means
// the loop missed cycles, which are counted as slips (F Prime's rate group keeps the same count).
#pragma once

#include <cstdint>

#include "runtime/platform/linux/enum_list.h"
#include "runtime/platform/linux/os_error.h"

namespace acas::platform {

inline constexpr std::uint64_t kFlightCyclePeriodNs = 1'000'000'000;  // the 1 Hz advisory cycle
// Periods a test may ask for: long enough to be a period, short of a minute.
inline constexpr std::uint64_t kMinCyclePeriodNs = 100'000;
inline constexpr std::uint64_t kMaxCyclePeriodNs = 60'000'000'000;

// TimerStatus's enumerators and printable names, one list (enum_list.h).
#define ACAS_TIMER_STATUSES(X)                                       \
  /* read: at least one period expired */                            \
  X(kOk, "ok")                                                       \
  /* read: no period expired since the last read */                  \
  X(kNotExpired, "not expired")                                      \
  /* start: period outside [kMinCyclePeriodNs, kMaxCyclePeriodNs] */ \
  X(kBadPeriod, "bad period")                                        \
  X(kNotStarted, "timer not started")                                \
  /* see os_error() */                                               \
  X(kOsError, "timer system call failed")

enum class TimerStatus : std::uint8_t { ACAS_TIMER_STATUSES(ACAS_ENUMERATOR) };

const char* to_string(TimerStatus status);

class CycleTimer {
 public:
  CycleTimer() = default;
  CycleTimer(const CycleTimer&) = delete;
  CycleTimer& operator=(const CycleTimer&) = delete;
  CycleTimer(CycleTimer&&) = delete;
  CycleTimer& operator=(CycleTimer&&) = delete;
  ~CycleTimer();

  // Arms a non-blocking timer whose first expiry is one period from now (restarts a running one)
  // and zeroes the counts, which stop() leaves readable.
  TimerStatus start(std::uint64_t period_ns = kFlightCyclePeriodNs);
  // Expirations since the last read (kOk, `expirations` >= 1) or none (kNotExpired, 0).
  TimerStatus read(std::uint64_t& expirations);
  void stop();

  int fd() const { return fd_; }
  std::uint64_t period_ns() const { return period_ns_; }
  std::uint64_t expirations() const { return expirations_; }  // since start
  std::uint64_t slipped() const { return slipped_; }          // expirations beyond one per read
  const OsError& os_error() const { return os_error_; }

 private:
  TimerStatus fail(const char* call, int error);

  int fd_ = -1;
  std::uint64_t period_ns_ = 0;
  std::uint64_t expirations_ = 0;
  std::uint64_t slipped_ = 0;
  OsError os_error_;
};

}  // namespace acas::platform
