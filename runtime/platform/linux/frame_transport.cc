#include "runtime/platform/linux/frame_transport.h"

#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace acas::platform {
namespace {

static_assert(kWireFrameBytes == CAN_MTU && sizeof(can_frame) == CAN_MTU);
static_assert(kWireFdFrameBytes == CANFD_MTU);
static_assert(kReceiveBufferBytes > kWireFdFrameBytes);
static_assert(can::kMaxExtendedId == CAN_EFF_MASK && can::kMaxDataBytes == CAN_MAX_DLEN);
// CanErrorClass values are the bit positions of the kernel's error classes.
static_assert(CAN_ERR_TX_TIMEOUT == 1U << static_cast<unsigned>(CanErrorClass::kTxTimeout));
static_assert(CAN_ERR_LOSTARB == 1U << static_cast<unsigned>(CanErrorClass::kLostArbitration));
static_assert(CAN_ERR_CRTL == 1U << static_cast<unsigned>(CanErrorClass::kController));
static_assert(CAN_ERR_PROT == 1U << static_cast<unsigned>(CanErrorClass::kProtocol));
static_assert(CAN_ERR_TRX == 1U << static_cast<unsigned>(CanErrorClass::kTransceiver));
static_assert(CAN_ERR_ACK == 1U << static_cast<unsigned>(CanErrorClass::kNoAck));
static_assert(CAN_ERR_BUSOFF == 1U << static_cast<unsigned>(CanErrorClass::kBusOff));
static_assert(CAN_ERR_BUSERROR == 1U << static_cast<unsigned>(CanErrorClass::kBusError));
static_assert(CAN_ERR_RESTARTED == 1U << static_cast<unsigned>(CanErrorClass::kRestarted));
static_assert(CAN_ERR_CNT == 1U << static_cast<unsigned>(CanErrorClass::kErrorCounter));
static_assert(kCanErrorClassCount == static_cast<std::size_t>(CanErrorClass::kErrorCounter) + 1);
static_assert(kDropReasonCount == static_cast<std::size_t>(DropReason::kNotSubscribed) + 1);

can_frame read_wire(std::span<const std::uint8_t> datagram) {
  can_frame wire{};
  std::memcpy(&wire, datagram.data(), sizeof wire);
  return wire;
}

constexpr std::array kTransportStatusNames{ACAS_TRANSPORT_STATUSES(ACAS_ENUM_NAME)};
constexpr std::array kDropReasonNames{ACAS_DROP_REASONS(ACAS_ENUM_NAME)};
constexpr std::array kCanErrorClassNames{ACAS_CAN_ERROR_CLASSES(ACAS_ENUM_NAME)};

}  // namespace

const char* to_string(TransportStatus status) {
  return enum_name(kTransportStatusNames, status, "unknown transport status");
}

const char* to_string(DropReason reason) {
  return enum_name(kDropReasonNames, reason, "unknown drop reason");
}

const char* to_string(CanErrorClass error_class) {
  return enum_name(kCanErrorClassNames, error_class, "unknown CAN error class");
}

FrameTransport::~FrameTransport() {
  close();
}

void FrameTransport::close() {
  if (fd_ >= 0) {
    // Linux releases the descriptor even when close() reports an error; there is nothing to retry.
    (void)::close(fd_);
    fd_ = -1;
  }
}

void FrameTransport::adopt_fd(int fd) {
  close();
  fd_ = fd;
}

TransportStatus FrameTransport::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > filters_.size()) {
    return TransportStatus::kBadArgument;
  }
  for (const CanFilter& filter : filters) {
    if (filter.id > can::kMaxExtendedId || filter.mask > can::kMaxExtendedId) {
      return TransportStatus::kBadArgument;
    }
  }
  std::copy(filters.begin(), filters.end(), filters_.begin());
  filter_count_ = filters.size();
  return TransportStatus::kOk;
}

bool FrameTransport::subscribed(std::uint32_t id) const {
  return std::any_of(filters_.begin(), filters_.begin() + static_cast<long>(filter_count_),
                     [id](const CanFilter& f) { return (id & f.mask) == (f.id & f.mask); });
}

long FrameTransport::recv_datagram(std::span<std::uint8_t> buffer, int& error) const {
  const ssize_t bytes = ::recv(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT | MSG_TRUNC);
  error = bytes < 0 ? errno : 0;
  return bytes;
}

TransportStatus FrameTransport::accept(std::span<const std::uint8_t> datagram, can::Frame& frame) {
  DropReason reason = DropReason::kBadLength;
  if (datagram.size() == kWireFdFrameBytes) {
    reason = DropReason::kFd;
  } else if (datagram.size() == kWireFrameBytes) {
    const can_frame wire = read_wire(datagram);
    if ((wire.can_id & CAN_ERR_FLAG) != 0U) {
      last_error_frame_.classes = wire.can_id & CAN_ERR_MASK;
      std::copy(std::begin(wire.data), std::end(wire.data), last_error_frame_.detail.begin());
      saturating_increment(counters_.error_frames);
      for (std::size_t c = 0; c < kCanErrorClassCount; ++c) {
        if (last_error_frame_.has(static_cast<CanErrorClass>(c))) {
          saturating_increment(counters_.error_classes[c]);
        }
      }
      return TransportStatus::kErrorFrame;
    }
    const std::uint32_t id = wire.can_id & CAN_EFF_MASK;
    if ((wire.can_id & CAN_EFF_FLAG) == 0U) {
      reason = DropReason::kStandardId;
    } else if ((wire.can_id & CAN_RTR_FLAG) != 0U) {
      reason = DropReason::kRemote;
    } else if (wire.len > CAN_MAX_DLEN) {
      reason = DropReason::kBadLength;
    } else if (!subscribed(id)) {
      reason = DropReason::kNotSubscribed;
    } else {
      frame.id = id;
      frame.dlc = wire.len;
      frame.data.fill(0);  // the Frame contract: bytes past dlc are zero, whatever the wire held
      std::copy_n(std::begin(wire.data), wire.len, frame.data.begin());
      saturating_increment(counters_.received);
      return TransportStatus::kOk;
    }
  }
  saturating_increment(counters_.dropped[static_cast<std::size_t>(reason)]);
  return TransportStatus::kDropped;
}

TransportStatus FrameTransport::send_datagram(const can::Frame& frame, int& error) {
  error = 0;
  if (fd_ < 0) {
    return TransportStatus::kNotOpen;
  }
  if (frame.id > can::kMaxExtendedId || frame.dlc > can::kMaxDataBytes) {
    return TransportStatus::kBadFrame;
  }
  can_frame wire{};
  wire.can_id = frame.id | CAN_EFF_FLAG;
  wire.len = frame.dlc;
  std::copy_n(frame.data.begin(), frame.dlc, std::begin(wire.data));
  const ssize_t bytes = ::send(fd_, &wire, sizeof wire, MSG_DONTWAIT | MSG_NOSIGNAL);
  if (bytes == static_cast<ssize_t>(sizeof wire)) {
    saturating_increment(counters_.sent);
    return TransportStatus::kOk;
  }
  error = bytes < 0 ? errno : EMSGSIZE;  // a datagram socket never writes part of one
  // A full CAN transmit queue reports ENOBUFS rather than EAGAIN.
  if (error == EAGAIN || error == EWOULDBLOCK || error == ENOBUFS) {
    saturating_increment(counters_.send_would_block);
    return TransportStatus::kWouldBlock;
  }
  return TransportStatus::kIoError;
}

TransportStatus FrameTransport::fail(const char* call, int error, TransportStatus status) {
  os_error_.call = call;
  os_error_.error = error;
  if (status == TransportStatus::kIoError) {
    saturating_increment(counters_.io_errors);
  }
  return status;
}

}  // namespace acas::platform
