#include "runtime/core/can/messages.h"

namespace acas::can {

const std::array<MessageInfo, kMessageCount> kMessages = {{
    {MessageKind::kAdvisory, "ADVISORY", kAdvisoryId, 8},
    {MessageKind::kSync, "SYNC", kSyncId, 6},
    {MessageKind::kOwnshipState, "OWNSHIP_STATE", kOwnshipStateId, 8},
    {MessageKind::kIntruderHpos, "INTRUDER_HPOS", kIntruderHposId, 8},
    {MessageKind::kIntruderHvel, "INTRUDER_HVEL", kIntruderHvelId, 7},
    {MessageKind::kIntruderVert, "INTRUDER_VERT", kIntruderVertId, 7},
    {MessageKind::kStatus, "STATUS", kStatusId, 8},
    {MessageKind::kQValues, "QVALUES", kQValuesId, 8},
}};

MessageKind classify(std::uint32_t id) {
  for (const MessageInfo& info : kMessages) {
    if (info.id == id) {
      return info.kind;
    }
  }
  return MessageKind::kUnknown;
}

const char* to_string(MessageKind kind) {
  const auto index = static_cast<std::size_t>(kind);
  return index < kMessages.size() ? kMessages[index].name : "unknown";
}

const char* to_string(Mode mode) {
  switch (mode) {
    case Mode::kInit:
      return "INIT";
    case Mode::kArmed:
      return "ARMED";
    case Mode::kDegraded:
      return "DEGRADED";
    case Mode::kFault:
      return "FAULT";
  }
  return "unknown mode";
}

const char* to_string(StatusReason reason) {
  switch (reason) {
    case StatusReason::kNone:
      return "none";
    case StatusReason::kStarting:
      return "starting";
    case StatusReason::kNoBlob:
      return "no blob";
    case StatusReason::kBlobRejected:
      return "blob rejected";
    case StatusReason::kNoOwnship:
      return "no ownship state";
    case StatusReason::kOwnshipInvalid:
      return "ownship invalid";
    case StatusReason::kInterfaceDown:
      return "interface down";
    case StatusReason::kBusError:
      return "bus error";
    case StatusReason::kTrackDropped:
      return "track dropped";
    case StatusReason::kTrackTableFull:
      return "track table full";
    case StatusReason::kCycleSlip:
      return "cycle slip";
    case StatusReason::kInferenceError:
      return "inference error";
  }
  return "unknown reason";
}

const char* to_string(FrameCounter counter) {
  switch (counter) {
    case FrameCounter::kRejectedCrc:
      return "rejected: CRC";
    case FrameCounter::kRejectedCounter:
      return "rejected: counter";
    case FrameCounter::kRejectedRange:
      return "rejected: range";
    case FrameCounter::kRejectedLength:
      return "rejected: length";
    case FrameCounter::kRejectedReserved:
      return "rejected: reserved bits";
    case FrameCounter::kRejectedUnknownId:
      return "rejected: unknown id";
    case FrameCounter::kRejectedFormat:
      return "rejected: format";
    case FrameCounter::kRejectedStale:
      return "rejected: stale";
    case FrameCounter::kRejectedCapacity:
      return "rejected: capacity";
    case FrameCounter::kBusErrors:
      return "bus errors";
    case FrameCounter::kTxFailures:
      return "tx failures";
    case FrameCounter::kRxOverruns:
      return "rx overruns";
  }
  return "unknown counter";
}

}  // namespace acas::can
