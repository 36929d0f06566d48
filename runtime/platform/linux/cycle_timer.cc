#include "runtime/platform/linux/cycle_timer.h"

#include <sys/timerfd.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <ctime>

namespace acas::platform {
namespace {

constexpr std::uint64_t kNsPerSecond = 1'000'000'000;

timespec to_timespec(std::uint64_t ns) {
  timespec out{};
  out.tv_sec = static_cast<time_t>(ns / kNsPerSecond);
  out.tv_nsec = static_cast<long>(ns % kNsPerSecond);
  return out;
}

constexpr std::array kTimerStatusNames{ACAS_TIMER_STATUSES(ACAS_ENUM_NAME)};

}  // namespace

const char* to_string(TimerStatus status) {
  return enum_name(kTimerStatusNames, status, "unknown timer status");
}

CycleTimer::~CycleTimer() {
  stop();
}

TimerStatus CycleTimer::start(std::uint64_t period_ns) {
  stop();
  if (period_ns < kMinCyclePeriodNs || period_ns > kMaxCyclePeriodNs) {
    return TimerStatus::kBadPeriod;
  }
  fd_ = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  if (fd_ < 0) {
    return fail("timerfd_create(CLOCK_MONOTONIC)", errno);
  }
  itimerspec spec{};
  spec.it_interval = to_timespec(period_ns);
  spec.it_value = spec.it_interval;
  if (timerfd_settime(fd_, 0, &spec, nullptr) != 0) {
    const int error = errno;
    stop();
    return fail("timerfd_settime", error);
  }
  period_ns_ = period_ns;
  expirations_ = 0;
  slipped_ = 0;
  return TimerStatus::kOk;
}

TimerStatus CycleTimer::read(std::uint64_t& expirations) {
  expirations = 0;
  if (fd_ < 0) {
    return TimerStatus::kNotStarted;
  }
  std::uint64_t count = 0;
  const ssize_t bytes = ::read(fd_, &count, sizeof count);
  if (bytes < 0) {
    return errno == EAGAIN ? TimerStatus::kNotExpired : fail("read(timerfd)", errno);
  }
  if (bytes != static_cast<ssize_t>(sizeof count) || count == 0) {
    return fail("read(timerfd)", EIO);  // the kernel always writes one non-zero 8-byte count
  }
  expirations = count;
  expirations_ += count;
  slipped_ += count - 1;
  return TimerStatus::kOk;
}

void CycleTimer::stop() {
  if (fd_ >= 0) {
    (void)::close(fd_);  // Linux releases the descriptor even when close() reports an error
    fd_ = -1;
  }
  period_ns_ = 0;
}

TimerStatus CycleTimer::fail(const char* call, int error) {
  os_error_.call = call;
  os_error_.error = error;
  return TimerStatus::kOsError;
}

}  // namespace acas::platform
