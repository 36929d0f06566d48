#include "runtime/platform/linux/socketcan_transport.h"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace acas::platform {
namespace {

static_assert(kInterfaceNameBytes == IFNAMSIZ);

// Errors that mean the interface is down or no longer there, rather than a broken socket.
bool link_error(int error) {
  return error == ENETDOWN || error == ENODEV || error == ENXIO;
}

// The filters as the kernel takes them: extended data frames only (EFF set, RTR clear).
std::array<can_filter, config::kMaxCanFilters> kernel_filters(std::span<const CanFilter> filters) {
  std::array<can_filter, config::kMaxCanFilters> out{};
  for (std::size_t i = 0; i < filters.size() && i < out.size(); ++i) {
    out[i].can_id = filters[i].id | CAN_EFF_FLAG;
    out[i].can_mask = filters[i].mask | CAN_EFF_FLAG | CAN_RTR_FLAG;
  }
  return out;
}

// `name` is zero-terminated: open() keeps at most IFNAMSIZ - 1 characters.
ifreq interface_request(const std::array<char, kInterfaceNameBytes>& name) {
  ifreq request{};
  std::copy(name.begin(), name.end(), std::begin(request.ifr_name));
  return request;
}

}  // namespace

TransportStatus SocketCanTransport::open(const char* interface,
                                         std::span<const CanFilter> filters) {
  close();
  configured_ = false;
  link_status_ = TransportStatus::kNotOpen;
  if (interface == nullptr) {
    return TransportStatus::kBadArgument;
  }
  const std::size_t length = strnlen(interface, kInterfaceNameBytes);
  if (length == 0 || length == kInterfaceNameBytes ||
      set_filters(filters) != TransportStatus::kOk) {
    return TransportStatus::kBadArgument;
  }
  name_.fill('\0');
  std::copy_n(interface, length, name_.begin());
  configured_ = true;
  return connect();
}

TransportStatus SocketCanTransport::reopen() {
  if (!configured_) {
    return TransportStatus::kNotOpen;
  }
  const TransportStatus status = connect();
  if (status == TransportStatus::kOk) {
    saturating_increment(mutable_counters().reopened);
  }
  return status;
}

TransportStatus SocketCanTransport::connect() {
  link_status_ = connect_socket();
  return link_status_;
}

TransportStatus SocketCanTransport::connect_socket() {
  close();
  ifindex_ = 0;
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int error = errno;
    const bool no_can = error == EAFNOSUPPORT || error == EPROTONOSUPPORT ||
                        error == ESOCKTNOSUPPORT || error == EPERM || error == EACCES;
    return fail("socket(PF_CAN, SOCK_RAW, CAN_RAW)", error,
                no_can ? TransportStatus::kUnavailable : TransportStatus::kIoError);
  }
  adopt_fd(fd);
  const TransportStatus status = configure_socket();
  if (status != TransportStatus::kOk) {
    close();
    return status;
  }
  return TransportStatus::kOk;
}

TransportStatus SocketCanTransport::configure_socket() {
  const unsigned index = if_nametoindex(name_.data());
  if (index == 0) {
    return fail("if_nametoindex", errno, TransportStatus::kNoSuchInterface);
  }
  const std::array<can_filter, config::kMaxCanFilters> kernel = kernel_filters(filters());
  if (setsockopt(fd(), SOL_CAN_RAW, CAN_RAW_FILTER, kernel.data(),
                 static_cast<socklen_t>(filters().size() * sizeof(can_filter))) != 0) {
    return fail("setsockopt(CAN_RAW_FILTER)", errno, TransportStatus::kIoError);
  }
  const can_err_mask_t all_errors = CAN_ERR_MASK;
  if (setsockopt(fd(), SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &all_errors, sizeof all_errors) != 0) {
    return fail("setsockopt(CAN_RAW_ERR_FILTER)", errno, TransportStatus::kIoError);
  }
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (bind(fd(), reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int error = errno;  // ENODEV: the interface vanished meanwhile, or it is not CAN
    return fail("bind(AF_CAN)", error,
                link_error(error) ? TransportStatus::kNoSuchInterface : TransportStatus::kIoError);
  }
  ifindex_ = index;
  ifreq request = interface_request(name_);
  if (ioctl(fd(), SIOCGIFFLAGS, &request) != 0) {
    return fail("ioctl(SIOCGIFFLAGS)", errno, TransportStatus::kIoError);
  }
  if ((static_cast<unsigned>(request.ifr_flags) & IFF_UP) == 0U) {
    return fail("ioctl(SIOCGIFFLAGS)", ENETDOWN, TransportStatus::kInterfaceDown);
  }
  return TransportStatus::kOk;
}

TransportStatus SocketCanTransport::check_link() {
  if (!configured_) {
    return TransportStatus::kNotOpen;
  }
  if (fd() < 0) {
    return closed_status();
  }
  ifreq request = interface_request(name_);
  if (ioctl(fd(), SIOCGIFINDEX, &request) != 0) {
    return link_lost("ioctl(SIOCGIFINDEX)", errno);
  }
  if (static_cast<unsigned>(request.ifr_ifindex) != ifindex_) {
    return link_lost("ioctl(SIOCGIFINDEX)", ENODEV);  // deleted and re-created: rebind
  }
  if (ioctl(fd(), SIOCGIFFLAGS, &request) != 0) {
    return link_lost("ioctl(SIOCGIFFLAGS)", errno);
  }
  if ((static_cast<unsigned>(request.ifr_flags) & IFF_UP) == 0U) {
    return link_lost("ioctl(SIOCGIFFLAGS)", ENETDOWN);
  }
  return TransportStatus::kOk;
}

TransportStatus SocketCanTransport::send(const can::Frame& frame) {
  if (fd() < 0) {
    return closed_status();
  }
  int error = 0;
  const TransportStatus status = send_datagram(frame, error);
  return status == TransportStatus::kIoError ? io_failed("send", error) : status;
}

TransportStatus SocketCanTransport::receive(can::Frame& frame) {
  if (fd() < 0) {
    return closed_status();
  }
  std::array<std::uint8_t, kReceiveBufferBytes> buffer{};
  int error = 0;
  const long bytes = recv_datagram(buffer, error);
  if (bytes < 0) {
    if (error == EAGAIN || error == EWOULDBLOCK) {
      return TransportStatus::kWouldBlock;
    }
    return io_failed("recv", error);
  }
  const std::size_t length = std::min(static_cast<std::size_t>(bytes), buffer.size());
  return accept(std::span<const std::uint8_t>(buffer.data(), length), frame);
}

TransportStatus SocketCanTransport::closed_status() const {
  // A socket the owner closed after a good connect is not open; otherwise the cause stands.
  return link_status_ == TransportStatus::kOk ? TransportStatus::kNotOpen : link_status_;
}

TransportStatus SocketCanTransport::io_failed(const char* call, int error) {
  return link_error(error) ? link_lost(call, error) : fail(call, error, TransportStatus::kIoError);
}

TransportStatus SocketCanTransport::link_lost(const char* call, int error) {
  close();
  link_status_ = TransportStatus::kInterfaceDown;
  saturating_increment(mutable_counters().link_lost);
  return fail(call, error, TransportStatus::kInterfaceDown);
}

}  // namespace acas::platform
