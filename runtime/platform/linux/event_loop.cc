#include "runtime/platform/linux/event_loop.h"

#include <pthread.h>
#include <sys/epoll.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <cerrno>

namespace acas::platform {
namespace {

// epoll data of the signalfd; the watched sources use their index.
constexpr std::uint32_t kSignalTag = kEventSourceCount;

sigset_t stop_signals() {
  sigset_t set{};
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

void close_fd(int& fd) {
  if (fd >= 0) {
    (void)::close(fd);  // Linux releases the descriptor even when close() reports an error
    fd = -1;
  }
}

constexpr std::array kEventStatusNames{ACAS_EVENT_STATUSES(ACAS_ENUM_NAME)};

}  // namespace

const char* to_string(EventStatus status) {
  return enum_name(kEventStatusNames, status, "unknown event status");
}

EventLoop::~EventLoop() {
  close();
}

EventStatus EventLoop::open() {
  close();
  const sigset_t signals = stop_signals();
  const int error = pthread_sigmask(SIG_BLOCK, &signals, &previous_mask_);
  if (error != 0) {
    return fail("pthread_sigmask(SIG_BLOCK)", error);
  }
  mask_changed_ = true;
  signal_fd_ = signalfd(-1, &signals, SFD_NONBLOCK | SFD_CLOEXEC);
  if (signal_fd_ < 0) {
    const int signal_error = errno;
    close();
    return fail("signalfd", signal_error);
  }
  epoll_fd_ = epoll_create1(EPOLL_CLOEXEC);
  if (epoll_fd_ < 0) {
    const int epoll_error = errno;
    close();
    return fail("epoll_create1", epoll_error);
  }
  epoll_event event{};
  event.events = EPOLLIN;
  event.data.u32 = kSignalTag;
  if (epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, signal_fd_, &event) != 0) {
    const int ctl_error = errno;
    close();
    return fail("epoll_ctl(ADD signalfd)", ctl_error);
  }
  return EventStatus::kOk;
}

bool EventLoop::watched_elsewhere(std::size_t source, int fd) const {
  for (std::size_t other = 0; other < kEventSourceCount; ++other) {
    if (other != source && watched_[other] == fd) {
      return true;
    }
  }
  return false;
}

EventStatus EventLoop::watch(EventSource source, int fd) {
  if (epoll_fd_ < 0) {
    return EventStatus::kNotOpen;
  }
  const auto index = static_cast<std::size_t>(source);
  if (index >= kEventSourceCount || fd < -1 || fd == signal_fd_ || fd == epoll_fd_ ||
      (fd >= 0 && watched_elsewhere(index, fd))) {
    return EventStatus::kBadArgument;
  }
  // The old descriptor may be closed already (epoll then forgot it) and its number reused by
  // another source: only a number no other source uses is removed; ENOENT / EBADF mean gone.
  const int previous = watched_[index];
  watched_[index] = -1;
  if (previous >= 0 && !watched_elsewhere(index, previous) &&
      epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, previous, nullptr) != 0 && errno != ENOENT &&
      errno != EBADF) {
    return fail("epoll_ctl(DEL)", errno);
  }
  if (fd < 0) {
    return EventStatus::kOk;
  }
  epoll_event event{};
  event.events = EPOLLIN;  // errors and hang-ups are always reported
  event.data.u32 = static_cast<std::uint32_t>(index);
  if (epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &event) != 0) {
    return fail("epoll_ctl(ADD)", errno);
  }
  watched_[index] = fd;
  return EventStatus::kOk;
}

EventStatus EventLoop::wait(int timeout_ms, ReadyEvents& ready) {
  ready = ReadyEvents{};
  if (epoll_fd_ < 0) {
    return EventStatus::kNotOpen;
  }
  if (timeout_ms < 0 || timeout_ms > kMaxWaitMs) {
    return EventStatus::kBadArgument;
  }
  std::array<epoll_event, kEventSourceCount + 1> events{};
  const int count =
      epoll_wait(epoll_fd_, events.data(), static_cast<int>(events.size()), timeout_ms);
  if (count < 0) {
    return errno == EINTR ? EventStatus::kInterrupted : fail("epoll_wait", errno);
  }
  for (int i = 0; i < count; ++i) {
    const std::uint32_t tag = events[static_cast<std::size_t>(i)].data.u32;
    if (tag == static_cast<std::uint32_t>(EventSource::kTimer)) {
      ready.timer = true;
    } else if (tag == static_cast<std::uint32_t>(EventSource::kTransport)) {
      ready.transport = true;
    } else if (tag == kSignalTag) {
      ready.stop_signal = read_stop_signal();
    }
  }
  return ready.any() ? EventStatus::kOk : EventStatus::kTimedOut;
}

int EventLoop::read_stop_signal() {
  // At most one of each standard signal is pending: two reads drain the signalfd.
  int stop = 0;
  for (int i = 0; i < 2; ++i) {
    signalfd_siginfo info{};
    if (::read(signal_fd_, &info, sizeof info) != static_cast<ssize_t>(sizeof info)) {
      break;
    }
    stop = stop == 0 ? static_cast<int>(info.ssi_signo) : stop;
  }
  return stop;
}

void EventLoop::close() {
  close_fd(epoll_fd_);
  if (signal_fd_ >= 0) {
    (void)read_stop_signal();  // a stop requested while closing is the stop under way
  }
  close_fd(signal_fd_);
  if (mask_changed_) {
    (void)pthread_sigmask(SIG_SETMASK, &previous_mask_, nullptr);
    mask_changed_ = false;
  }
  watched_.fill(-1);
}

EventStatus EventLoop::fail(const char* call, int error) {
  os_error_.call = call;
  os_error_.error = error;
  return EventStatus::kOsError;
}

}  // namespace acas::platform
