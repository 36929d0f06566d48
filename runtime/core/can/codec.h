// Pure, stateless encoding and decoding of the messages of schemas/acas.dbc (messages.h).
//
// encode() checks every field against its range and writes the frame with its rolling counter
// and CRC; decode() checks, in this order, the identifier, the DLC, the CRC, every field's range
// (a multiplexor first), for the advisory that its fields agree, and that the reserved bits are
// zero. Nothing is clamped: a value the DBC does not allow is an error. On any status other than
// kOk the output is left as it was.
#pragma once

#include <cstdint>

#include "runtime/core/can/frame.h"
#include "runtime/core/can/messages.h"

namespace acas::can {

enum class CodecStatus : std::uint8_t {
  kOk,
  kWrongId,       // decode: the frame is another message (or none)
  kBadLength,     // decode: DLC other than the message's
  kBadCrc,        // decode: CRC-8 mismatch (corrupted, or sent under another identifier)
  kOutOfRange,    // a field beyond its [min|max], a non-finite value, an unknown multiplexor
  kReservedBits,  // decode: a bit no signal covers is set
  kInconsistent,  // advisory: senses, alert or strength disagree with the action
};
const char* to_string(CodecStatus status);

// The status frame counter a rejected frame is counted under (kRejectedRange for kOk, which is
// no rejection; callers count only failures).
FrameCounter frame_counter_for(CodecStatus status);

// The CRC byte 0 of a frame must hold: CRC-8/SAE-J1850 over the identifier as 4 little-endian
// bytes (the data id) followed by data[1 .. dlc-1].
std::uint8_t frame_crc(const Frame& frame);

CodecStatus encode(const OwnshipStateMsg& msg, Frame& out);
CodecStatus encode(const IntruderHposMsg& msg, Frame& out);
CodecStatus encode(const IntruderHvelMsg& msg, Frame& out);
CodecStatus encode(const IntruderVertMsg& msg, Frame& out);
CodecStatus encode(const SyncMsg& msg, Frame& out);
CodecStatus encode(const AdvisoryMsg& msg, Frame& out);
CodecStatus encode(const QValueMsg& msg, Frame& out);
CodecStatus encode(const StatusMsg& msg, Frame& out);  // the page msg.page of msg.report

CodecStatus decode(const Frame& frame, OwnshipStateMsg& out);
CodecStatus decode(const Frame& frame, IntruderHposMsg& out);
CodecStatus decode(const Frame& frame, IntruderHvelMsg& out);
CodecStatus decode(const Frame& frame, IntruderVertMsg& out);
CodecStatus decode(const Frame& frame, SyncMsg& out);
CodecStatus decode(const Frame& frame, AdvisoryMsg& out);
CodecStatus decode(const Frame& frame, QValueMsg& out);
// Sets out.counter, out.page and that page's fields of out.report; other fields keep their values.
CodecStatus decode(const Frame& frame, StatusMsg& out);

}  // namespace acas::can
