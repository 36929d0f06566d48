#include "runtime/platform/linux/unix_transport.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <array>
#include <cerrno>

namespace acas::platform {

TransportStatus UnixTransport::make_pair(UnixTransport& a, std::span<const CanFilter> a_filters,
                                         UnixTransport& b, std::span<const CanFilter> b_filters) {
  if (&a == &b) {
    return TransportStatus::kBadArgument;
  }
  std::array<int, 2> fds{-1, -1};
  if (socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, fds.data()) != 0) {
    return a.fail("socketpair(AF_UNIX, SOCK_SEQPACKET)", errno, TransportStatus::kIoError);
  }
  const TransportStatus a_status = a.adopt(fds[0], a_filters);
  const TransportStatus b_status = b.adopt(fds[1], b_filters);
  if (a_status != TransportStatus::kOk || b_status != TransportStatus::kOk) {
    a.close();
    b.close();
    return a_status != TransportStatus::kOk ? a_status : b_status;
  }
  return TransportStatus::kOk;
}

TransportStatus UnixTransport::adopt(int fd, std::span<const CanFilter> filters) {
  adopt_fd(fd);  // owned from here on, also when it is refused below
  peer_closed_ = false;
  if (fd < 0 || set_filters(filters) != TransportStatus::kOk) {
    close();
    return TransportStatus::kBadArgument;
  }
  int type = 0;
  socklen_t type_size = sizeof type;
  const bool asked = getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &type_size) == 0;
  if (!asked || type != SOCK_SEQPACKET) {
    const int error = asked ? EPROTOTYPE : errno;
    close();
    return fail("getsockopt(SO_TYPE) (SOCK_SEQPACKET expected)", error,
                TransportStatus::kBadArgument);
  }
  const int flags = fcntl(fd, F_GETFL);
  if (flags < 0 || fcntl(fd, F_SETFL, static_cast<unsigned>(flags) | O_NONBLOCK) != 0) {
    const int error = errno;
    close();
    return fail("fcntl(O_NONBLOCK)", error, TransportStatus::kIoError);
  }
  return TransportStatus::kOk;
}

TransportStatus UnixTransport::send(const can::Frame& frame) {
  if (peer_closed_) {
    return TransportStatus::kPeerClosed;
  }
  int error = 0;
  const TransportStatus status = send_datagram(frame, error);
  if (status != TransportStatus::kIoError) {
    return status;
  }
  // The frames the peer sent before it went may still be queued here: receive() drains them.
  if (error == EPIPE || error == ECONNRESET) {
    return fail("send", error, TransportStatus::kPeerClosed);
  }
  return fail("send", error, TransportStatus::kIoError);
}

TransportStatus UnixTransport::receive(can::Frame& frame) {
  if (peer_closed_) {
    return TransportStatus::kPeerClosed;
  }
  if (fd() < 0) {
    return TransportStatus::kNotOpen;
  }
  std::array<std::uint8_t, kReceiveBufferBytes> buffer{};
  int error = 0;
  const long bytes = recv_datagram(buffer, error);
  if (bytes < 0) {
    if (error == EAGAIN || error == EWOULDBLOCK) {
      return TransportStatus::kWouldBlock;
    }
    return error == ECONNRESET ? peer_closed() : fail("recv", error, TransportStatus::kIoError);
  }
  // End of stream and an empty datagram both read as 0 bytes; only after the first is the peer
  // hung up. (An empty datagram sent just before the peer closed counts as the close: neither
  // transport ever sends one.)
  if (bytes == 0 && peer_hung_up()) {
    return peer_closed();
  }
  const std::size_t length = std::min(static_cast<std::size_t>(bytes), buffer.size());
  return accept(std::span<const std::uint8_t>(buffer.data(), length), frame);
}

TransportStatus UnixTransport::check_link() {
  if (peer_closed_) {
    return TransportStatus::kPeerClosed;
  }
  return fd() < 0 ? TransportStatus::kNotOpen : TransportStatus::kOk;
}

bool UnixTransport::peer_hung_up() const {
  pollfd entry{fd(), POLLIN | POLLRDHUP, 0};
  if (poll(&entry, 1, 0) != 1) {
    return false;
  }
  return (static_cast<unsigned>(entry.revents) & (POLLRDHUP | POLLHUP)) != 0U;
}

TransportStatus UnixTransport::peer_closed() {
  close();
  peer_closed_ = true;
  saturating_increment(mutable_counters().link_lost);
  return TransportStatus::kPeerClosed;
}

}  // namespace acas::platform
