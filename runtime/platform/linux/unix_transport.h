// The same frames over a Unix SOCK_SEQPACKET socket pair, for hosts without CAN: in-process tests
// and host benchmarks run the flight code against it. Never a stand-in in the vcan tests.
//
// One datagram carries one frame in Linux's struct can_frame layout (README.md here), so both ends
// see exactly the bytes SocketCAN would deliver, and the base class refuses the same frames. Both
// ends are transports, each with its own receive filters, applied as the kernel would.
#pragma once

#include <span>

#include "runtime/platform/linux/frame_transport.h"

namespace acas::platform {

class UnixTransport final : public FrameTransport {
 public:
  UnixTransport() = default;
  UnixTransport(const UnixTransport&) = delete;
  UnixTransport& operator=(const UnixTransport&) = delete;
  UnixTransport(UnixTransport&&) = delete;
  UnixTransport& operator=(UnixTransport&&) = delete;
  ~UnixTransport() override = default;

  // Connects `a` and `b` by a new socket pair (each end non-blocking, close-on-exec).
  static TransportStatus make_pair(UnixTransport& a, std::span<const CanFilter> a_filters,
                                   UnixTransport& b, std::span<const CanFilter> b_filters);
  // Takes over one end of a SOCK_SEQPACKET pair made elsewhere (e.g. inherited by a child
  // process); it is made non-blocking.
  TransportStatus adopt(int fd, std::span<const CanFilter> filters);

  TransportStatus send(const can::Frame& frame) override;
  // kPeerClosed once the peer is gone and every frame it sent has been read.
  TransportStatus receive(can::Frame& frame) override;
  // A pair cannot be re-made from one end: kOk while open, kPeerClosed after the peer went.
  TransportStatus reopen() override { return check_link(); }
  TransportStatus check_link() override;

 private:
  bool peer_hung_up() const;
  TransportStatus peer_closed();

  bool peer_closed_ = false;
};

}  // namespace acas::platform
