// The transport that flies: a PF_CAN raw socket bound to one interface by name. The kernel filters
// by the identifiers the caller consumes (CAN_RAW_FILTER, extended data frames only) and reports
// every class of controller error frame (CAN_RAW_ERR_FILTER); the base class checks each frame
// again, since nothing from the bus is trusted.
//
// A lost link (the interface set down, or deleted) closes the socket and makes every call report
// why (kInterfaceDown, or what the last reopen found) until reopen() finds the interface up again:
// reopen() resolves the name afresh, so an interface that was deleted and re-created (a new
// ifindex) is found too. A kernel without CAN reports kUnavailable, with the errno in os_error().
#pragma once

#include <array>
#include <cstddef>
#include <span>

#include "runtime/platform/linux/frame_transport.h"

namespace acas::platform {

// IFNAMSIZ of <net/if.h>, the terminating zero included.
inline constexpr std::size_t kInterfaceNameBytes = 16;

class SocketCanTransport final : public FrameTransport {
 public:
  SocketCanTransport() = default;
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;
  SocketCanTransport(SocketCanTransport&&) = delete;
  SocketCanTransport& operator=(SocketCanTransport&&) = delete;
  ~SocketCanTransport() override = default;

  // Keeps the name and filters (kBadArgument when they are invalid, and nothing is kept), then
  // connects: kOk, kInterfaceDown or kNoSuchInterface (both retried by reopen()), kUnavailable,
  // kIoError.
  TransportStatus open(const char* interface, std::span<const CanFilter> filters);

  TransportStatus send(const can::Frame& frame) override;
  TransportStatus receive(can::Frame& frame) override;
  // Reconnects with the name and filters given to open(); each success counts as reopened.
  TransportStatus reopen() override;
  // Asks the kernel whether the interface bound to is still there and up (SIOCGIFINDEX and
  // SIOCGIFFLAGS); a lost link is closed and reported as kInterfaceDown.
  TransportStatus check_link() override;

  const char* interface_name() const { return name_.data(); }
  unsigned ifindex() const { return ifindex_; }

 private:
  // connect_socket(), remembered for closed_status().
  TransportStatus connect();
  TransportStatus connect_socket();
  TransportStatus configure_socket();
  // What calls report while there is no socket: why it is gone.
  TransportStatus closed_status() const;
  // Maps a failed send/recv: a lost link closes the socket.
  TransportStatus io_failed(const char* call, int error);
  TransportStatus link_lost(const char* call, int error);

  std::array<char, kInterfaceNameBytes> name_{};
  unsigned ifindex_ = 0;
  bool configured_ = false;
  TransportStatus link_status_ = TransportStatus::kNotOpen;
};

}  // namespace acas::platform
