// The flight code's only way to the bus. The flight core stays free of I/O: the platform pushes
// the frames a transport receives into it and sends the frames it returns. Two transports share
// this interface and the same wire bytes, Linux's 16-byte struct can_frame (README.md here):
// SocketCAN, the one that flies, and a Unix socket pair for hosts without CAN (in-process tests and
// host benchmarks, never the vcan tests).
//
// Nothing from the bus is trusted: a received frame reaches the caller only if it is a classic
// data frame with a 29-bit identifier, at most 8 bytes, matching a receive filter; everything else
// is counted by reason and refused (kDropped), and controller error frames are reported
// (kErrorFrame) and counted by class. Counters saturate instead of wrapping.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "runtime/core/can/frame.h"
#include "runtime/core/config/capacities.h"
#include "runtime/platform/linux/enum_list.h"
#include "runtime/platform/linux/os_error.h"
#include "runtime/platform/linux/saturating_count.h"

namespace acas::platform {

// TransportStatus's enumerators and printable names, one list (enum_list.h).
#define ACAS_TRANSPORT_STATUSES(X)                                                \
  X(kOk, "ok")                                                                    \
  /* receive: nothing queued; send: the queue is full, the frame was not sent */  \
  X(kWouldBlock, "would block")                                                   \
  /* receive: the controller reported bus trouble, see last_error_frame() */      \
  X(kErrorFrame, "CAN error frame")                                               \
  /* receive: a frame the flight code does not accept, counted, not passed on */  \
  X(kDropped, "frame dropped")                                                    \
  /* the CAN interface is down or gone; reopen() once it is back */               \
  X(kInterfaceDown, "interface down")                                             \
  /* open/reopen: no interface of that name (or not a CAN interface) */           \
  X(kNoSuchInterface, "no such CAN interface")                                    \
  /* the other end of a socket pair is gone */                                    \
  X(kPeerClosed, "peer closed")                                                   \
  /* this kernel cannot make the socket (no PF_CAN: CAN modules not loaded) */    \
  X(kUnavailable, "CAN unavailable on this kernel")                               \
  /* open: interface name empty or too long, too many filters, id over 29 bits */ \
  X(kBadArgument, "bad argument")                                                 \
  /* send: identifier over 29 bits or dlc over 8 */                               \
  X(kBadFrame, "bad frame (identifier over 29 bits or dlc over 8)")               \
  /* used before open, or after close */                                          \
  X(kNotOpen, "not open")                                                         \
  /* any other failed system call, see os_error() */                              \
  X(kIoError, "I/O error")

enum class TransportStatus : std::uint8_t { ACAS_TRANSPORT_STATUSES(ACAS_ENUMERATOR) };

const char* to_string(TransportStatus status);

// Why a received frame was refused: DropReason's enumerators and printable names, one list
// (enum_list.h).
#define ACAS_DROP_REASONS(X)                                             \
  /* 11-bit identifier: every message of schemas/acas.dbc is extended */ \
  X(kStandardId, "standard (11-bit) identifier")                         \
  /* remote transmission request */                                      \
  X(kRemote, "remote frame")                                             \
  /* CAN FD frame */                                                     \
  X(kFd, "CAN FD frame")                                                 \
  /* a datagram that is no classic frame, or a length field over 8 */    \
  X(kBadLength, "bad length")                                            \
  /* an identifier no receive filter asked for */                        \
  X(kNotSubscribed, "identifier not subscribed")

enum class DropReason : std::uint8_t { ACAS_DROP_REASONS(ACAS_ENUMERATOR) };
inline constexpr std::size_t kDropReasonCount = enum_count({ACAS_DROP_REASONS(ACAS_ENUM_NAME)});
const char* to_string(DropReason reason);

// The classes of a SocketCAN error frame, as bit positions of its identifier (linux/can/error.h):
// CanErrorClass's enumerators and printable names, one list (enum_list.h).
#define ACAS_CAN_ERROR_CLASSES(X)                                                \
  X(kTxTimeout, "TX timeout")                                                    \
  X(kLostArbitration, "lost arbitration")                                        \
  /* controller problems: overflows, error-passive / warning levels (data[1]) */ \
  X(kController, "controller problem")                                           \
  /* protocol violations (data[2], data[3]) */                                   \
  X(kProtocol, "protocol violation")                                             \
  X(kTransceiver, "transceiver status")                                          \
  X(kNoAck, "no ACK")                                                            \
  X(kBusOff, "bus off")                                                          \
  X(kBusError, "bus error")                                                      \
  /* the controller restarted after bus-off */                                   \
  X(kRestarted, "controller restarted")                                          \
  X(kErrorCounter, "error counter")

enum class CanErrorClass : std::uint8_t { ACAS_CAN_ERROR_CLASSES(ACAS_ENUMERATOR) };
inline constexpr std::size_t kCanErrorClassCount =
    enum_count({ACAS_CAN_ERROR_CLASSES(ACAS_ENUM_NAME)});
const char* to_string(CanErrorClass error_class);

// The wire: one struct can_frame per datagram; a receive buffer longer than a CAN FD frame, so
// that any other length is seen as what it is.
inline constexpr std::size_t kWireFrameBytes = 16;    // CAN_MTU
inline constexpr std::size_t kWireFdFrameBytes = 72;  // CANFD_MTU
inline constexpr std::size_t kReceiveBufferBytes = 80;

struct CanError {
  std::uint32_t classes = 0;  // bit (1 << CanErrorClass) for each class the frame reports
  std::array<std::uint8_t, can::kMaxDataBytes> detail{};

  bool has(CanErrorClass error_class) const {
    return (classes >> static_cast<unsigned>(error_class) & 1U) != 0;
  }
};

// Receives extended data frames whose identifier matches: (received & mask) == (id & mask), both
// 29-bit. An empty filter list receives no data frames (SocketCAN's rule), only error frames.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = can::kMaxExtendedId;  // exactly this identifier
};

// Mask 0 matches every identifier: for the far side of a link (test peers, bus monitors) that
// must see all traffic, never for the flight binary, which takes only what it consumes.
inline constexpr CanFilter kAnyFrame{0, 0};

struct TransportCounters {
  std::uint32_t received = 0;  // data frames passed to the caller
  std::uint32_t sent = 0;
  std::uint32_t send_would_block = 0;
  std::uint32_t error_frames = 0;
  std::array<std::uint32_t, kCanErrorClassCount> error_classes{};
  std::array<std::uint32_t, kDropReasonCount> dropped{};
  std::uint32_t link_lost = 0;  // times the interface went down or away (or the peer closed)
  std::uint32_t reopened = 0;   // times the link came back
  std::uint32_t io_errors = 0;

  std::uint32_t dropped_by(DropReason reason) const {
    return dropped[static_cast<std::size_t>(reason)];
  }
  std::uint32_t errors_of(CanErrorClass error_class) const {
    return error_classes[static_cast<std::size_t>(error_class)];
  }
};

// A transport owns one non-blocking file descriptor; fd() is -1 while it is closed or its link
// is down, and changes on reopen(), so the event loop watches the new one after each reopen.
class FrameTransport {
 public:
  FrameTransport() = default;
  FrameTransport(const FrameTransport&) = delete;
  FrameTransport& operator=(const FrameTransport&) = delete;
  FrameTransport(FrameTransport&&) = delete;
  FrameTransport& operator=(FrameTransport&&) = delete;
  virtual ~FrameTransport();

  // Sends one frame, never blocking.
  virtual TransportStatus send(const can::Frame& frame) = 0;
  // Takes one frame from the queue, never blocking: kOk fills `frame`; any other status leaves it
  // unspecified. Call until kWouldBlock (bounded by the caller) when fd() is readable.
  virtual TransportStatus receive(can::Frame& frame) = 0;
  // Brings a lost link back with the configuration given at open: kOk once it is usable again.
  virtual TransportStatus reopen() = 0;
  // Whether the link is usable now, without sending or receiving (a lost link is closed).
  virtual TransportStatus check_link() = 0;

  void close();
  int fd() const { return fd_; }
  const TransportCounters& counters() const { return counters_; }
  const CanError& last_error_frame() const { return last_error_frame_; }
  const OsError& os_error() const { return os_error_; }
  std::span<const CanFilter> filters() const { return {filters_.data(), filter_count_}; }

 protected:
  // Validates and stores the receive filters (kBadArgument when there are too many or an
  // identifier or mask is over 29 bits).
  TransportStatus set_filters(std::span<const CanFilter> filters);
  void adopt_fd(int fd);

  // One non-blocking recv() of a datagram: its length (for one longer than `buffer`, a length
  // over kWireFdFrameBytes; at most buffer.size() bytes are stored) or -1 with `error` set.
  long recv_datagram(std::span<std::uint8_t> buffer, int& error) const;
  // Classifies one received datagram and counts it.
  TransportStatus accept(std::span<const std::uint8_t> datagram, can::Frame& frame);
  // Validates, encodes and sends one frame: kOk, kBadFrame, kWouldBlock (counted), or kIoError
  // with `error` set for the transport to interpret.
  TransportStatus send_datagram(const can::Frame& frame, int& error);
  // Records a failed system call and returns `status`.
  TransportStatus fail(const char* call, int error, TransportStatus status);
  TransportCounters& mutable_counters() { return counters_; }

 private:
  bool subscribed(std::uint32_t id) const;

  int fd_ = -1;
  std::array<CanFilter, config::kMaxCanFilters> filters_{};
  std::size_t filter_count_ = 0;
  TransportCounters counters_;
  CanError last_error_frame_;
  OsError os_error_;
};

}  // namespace acas::platform
