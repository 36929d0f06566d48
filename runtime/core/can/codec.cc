#include "runtime/core/can/codec.h"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "runtime/core/can/bits.h"
#include "runtime/core/can/crc8.h"
#include "runtime/core/obs/observation.h"

namespace acas::can {

// The bus carries exactly what the flight observation is computed from (to_bus), and every
// value the bus can carry is one the observation accepts.
static_assert(obs::kPositionStepFt == 1.0F && obs::kVelocityStepFtS == 1.0F / 16.0F);
static_assert(kMaxAbsHorizontalFt <= obs::kMaxAbsPositionFt);
static_assert(kMaxAbsRelUpFt <= obs::kMaxAbsPositionFt);
static_assert(kMaxAbsVelocityFtS == obs::kMaxAbsVelocityFtS);

namespace {

// A signal: bits start .. start+length-1 of the payload word, raw values min .. max (two's
// complement when min < 0).
struct Field {
  std::uint8_t start;
  std::uint8_t length;
  std::int64_t min;
  std::int64_t max;
};

constexpr Field unsigned_field(std::uint8_t start, std::uint8_t length, std::int64_t max) {
  return {start, length, 0, max};
}
constexpr Field full_unsigned(std::uint8_t start, std::uint8_t length) {
  return unsigned_field(start, length, static_cast<std::int64_t>(bits::mask(length)));
}
constexpr Field flag_field(std::uint8_t start) {
  return unsigned_field(start, 1, 1);
}
// Signed, symmetric: |raw| <= limit / step.
constexpr Field scaled_field(std::uint8_t start, std::uint8_t length, float limit, float step) {
  const auto max = static_cast<std::int64_t>(limit / step);
  return {start, length, -max, max};
}

// E2E header of every message (AUTOSAR E2E profile 1 layout).
constexpr Field kCrc = full_unsigned(0, 8);
constexpr Field kCounter = full_unsigned(8, 4);
// The nibble after the counter: a message's multiplexor, sequence or first flag.
constexpr std::uint8_t kNibble = 12;

constexpr float kPositionStep = obs::kPositionStepFt;
constexpr float kVelocityStep = obs::kVelocityStepFtS;

constexpr Field velocity_field(std::uint8_t start) {
  return scaled_field(start, 16, kMaxAbsVelocityFtS, kVelocityStep);
}

namespace ownship {
constexpr Field kNavValid = flag_field(kNibble);
constexpr Field kVelNorth = velocity_field(16);
constexpr Field kVelEast = velocity_field(32);
constexpr Field kVelUp = velocity_field(48);
}  // namespace ownship

namespace track {
constexpr Field kSequence = unsigned_field(kNibble, 4, kSequenceModulo - 1);
constexpr Field kTrackId = unsigned_field(16, 8, kMaxTrackId);
constexpr Field kRelNorth = scaled_field(24, 20, kMaxAbsHorizontalFt, kPositionStep);
constexpr Field kRelEast = scaled_field(44, 20, kMaxAbsHorizontalFt, kPositionStep);
constexpr Field kVelNorth = velocity_field(24);
constexpr Field kVelEast = velocity_field(40);
constexpr Field kRelUp = scaled_field(24, 16, kMaxAbsRelUpFt, kPositionStep);
constexpr Field kVelUp = velocity_field(40);
}  // namespace track

namespace sync {
constexpr Field kReset = flag_field(kNibble);
constexpr Field kCycle = full_unsigned(16, 32);
}  // namespace sync

namespace adv {
constexpr Field kAction = unsigned_field(kNibble, 4, advisory::kActionCount - 1);
constexpr Field kCycle = full_unsigned(16, 32);
constexpr Field kVerticalSense = {48, 2, -1, 1};
constexpr Field kHorizontalSense = {50, 2, -1, 1};
constexpr Field kAlert = flag_field(52);
constexpr Field kStrength = unsigned_field(53, 3, kStandardStrength);
constexpr Field kThreatId = full_unsigned(56, 8);
}  // namespace adv

namespace qv {
constexpr Field kAction = unsigned_field(kNibble, 4, advisory::kActionCount - 1);
constexpr Field kQ = scaled_field(16, 32, kMaxAbsQ, kQStep);
constexpr Field kCycleLow = full_unsigned(48, 16);
}  // namespace qv

namespace status {
constexpr Field kPage = unsigned_field(kNibble, 4, kStatusPageCount - 1);
constexpr Field kMode = unsigned_field(16, 2, static_cast<std::int64_t>(Mode::kFault));
constexpr Field kReason = unsigned_field(18, 6, static_cast<std::int64_t>(kLastStatusReason));
constexpr Field kCycle = full_unsigned(24, 32);
constexpr Field kActiveTracks = full_unsigned(56, 8);
constexpr Field kLastCycleTime = full_unsigned(16, 24);
constexpr Field kMaxCycleTime = full_unsigned(40, 24);
constexpr Field kBlobId = full_unsigned(16, 32);
constexpr Field kBlobStatus = unsigned_field(48, 8, static_cast<std::int64_t>(kLastBlobStatus));
constexpr Field kKernel = unsigned_field(56, 8, static_cast<std::int64_t>(mlp::kKernelCount) - 1);
constexpr Field kCycleSlips = full_unsigned(16, 32);
constexpr Field kTracksDropped = full_unsigned(48, 16);
// Pages 4..7: three 16-bit frame counters each, in FrameCounter order.
constexpr std::uint8_t kFirstCounterPage = 4;
constexpr std::size_t kCountersPerPage = 3;
constexpr std::array<Field, kCountersPerPage> kCounterSlots = {
    full_unsigned(16, 16), full_unsigned(32, 16), full_unsigned(48, 16)};
static_assert(kFrameCounterCount == (kStatusPageCount - kFirstCounterPage) * kCountersPerPage);
}  // namespace status

// Encoding side of a field list: reads the message, writes the payload word. The same field
// list (a function template over the direction) drives both sides, so they cannot differ.
class Packer {
 public:
  template <class T>
  void integer(const Field& field, const T& value) {
    put(field, static_cast<std::int64_t>(value));
  }

  void scaled(const Field& field, float step, const float& value) {
    const float steps = value / step;  // exact: every step is a power of two
    // Also rejects NaN, and keeps the conversion below defined.
    if (!(steps >= static_cast<float>(field.min) - 1.0F &&
          steps <= static_cast<float>(field.max) + 1.0F)) {
      fail(CodecStatus::kOutOfRange);
      return;
    }
    // Nearest, ties to even: the rounding of obs::to_bus.
    put(field, static_cast<std::int64_t>(std::nearbyint(steps)));
  }

  void fail(CodecStatus status) {
    if (status_ == CodecStatus::kOk) {
      status_ = status;
    }
  }
  bool ok() const { return status_ == CodecStatus::kOk; }

  CodecStatus seal(const MessageInfo& info, std::uint8_t counter, Frame& out) {
    integer(kCounter, counter);
    if (!ok()) {
      return status_;
    }
    Frame frame;
    frame.id = info.id;
    bits::store(word_, info.dlc, frame);
    frame.data[0] = frame_crc(frame);
    out = frame;
    return CodecStatus::kOk;
  }

 private:
  void put(const Field& field, std::int64_t raw) {
    if (raw < field.min || raw > field.max) {
      fail(CodecStatus::kOutOfRange);
      return;
    }
    word_ = bits::insert(word_, field.start, field.length, static_cast<std::uint64_t>(raw));
  }

  std::uint64_t word_ = 0;
  CodecStatus status_ = CodecStatus::kOk;
};

// Decoding side: reads the payload word, writes the message. It remembers which bits the field
// list visited, so the reserved bits of each message (and of each multiplexed page) follow from
// the list itself.
class Unpacker {
 public:
  explicit Unpacker(const Frame& frame) : frame_(frame), word_(bits::load(frame)) {}

  CodecStatus open(const MessageInfo& info) {
    if (frame_.id != info.id) {
      status_ = CodecStatus::kWrongId;
    } else if (frame_.dlc != info.dlc) {
      status_ = CodecStatus::kBadLength;
    } else if (frame_.data[0] != frame_crc(frame_)) {
      status_ = CodecStatus::kBadCrc;
    }
    covered_ = bits::field_mask(kCrc.start, kCrc.length) |
               bits::field_mask(kCounter.start, kCounter.length);
    return status_;
  }

  template <class T>
  void integer(const Field& field, T& value) {
    std::int64_t raw = 0;
    if (get(field, raw)) {
      value = static_cast<T>(raw);
    }
  }

  void scaled(const Field& field, float step, float& value) {
    std::int64_t raw = 0;
    if (get(field, raw)) {
      value = static_cast<float>(raw) * step;
    }
  }

  void fail(CodecStatus status) {
    if (status_ == CodecStatus::kOk) {
      status_ = status;
    }
  }
  bool ok() const { return status_ == CodecStatus::kOk; }

  std::uint8_t counter() const {
    return static_cast<std::uint8_t>(bits::extract(word_, kCounter.start, kCounter.length));
  }

  // Final status: the first failure, else kReservedBits if a bit outside every visited field
  // is set.
  CodecStatus finish() {
    if (ok() && (word_ & ~covered_) != 0) {
      status_ = CodecStatus::kReservedBits;
    }
    return status_;
  }

 private:
  bool get(const Field& field, std::int64_t& raw) {
    if (!ok()) {
      return false;
    }
    covered_ |= bits::field_mask(field.start, field.length);
    const std::uint64_t bits = bits::extract(word_, field.start, field.length);
    raw = field.min < 0 ? bits::sign_extend(bits, field.length) : static_cast<std::int64_t>(bits);
    if (raw < field.min || raw > field.max) {
      fail(CodecStatus::kOutOfRange);
      return false;
    }
    return true;
  }

  const Frame& frame_;
  std::uint64_t word_;
  std::uint64_t covered_ = 0;
  CodecStatus status_ = CodecStatus::kOk;
};

// --- field lists, one per message: function objects over the direction (Packer or Unpacker)
// and the message type M (const when encoding).

struct OwnshipFields {
  template <class Io, class M>
  void operator()(Io& io, M& msg) const {
    io.integer(ownship::kNavValid, msg.nav_valid);
    io.scaled(ownship::kVelNorth, kVelocityStep, msg.vel_north);
    io.scaled(ownship::kVelEast, kVelocityStep, msg.vel_east);
    io.scaled(ownship::kVelUp, kVelocityStep, msg.vel_up);
  }
};

template <class Io, class M>
void track_key_fields(Io& io, M& msg) {
  io.integer(track::kSequence, msg.sequence);
  io.integer(track::kTrackId, msg.track_id);
}

struct HposFields {
  template <class Io, class M>
  void operator()(Io& io, M& msg) const {
    track_key_fields(io, msg);
    io.scaled(track::kRelNorth, kPositionStep, msg.rel_north);
    io.scaled(track::kRelEast, kPositionStep, msg.rel_east);
  }
};

struct HvelFields {
  template <class Io, class M>
  void operator()(Io& io, M& msg) const {
    track_key_fields(io, msg);
    io.scaled(track::kVelNorth, kVelocityStep, msg.vel_north);
    io.scaled(track::kVelEast, kVelocityStep, msg.vel_east);
  }
};

struct VertFields {
  template <class Io, class M>
  void operator()(Io& io, M& msg) const {
    track_key_fields(io, msg);
    io.scaled(track::kRelUp, kPositionStep, msg.rel_up);
    io.scaled(track::kVelUp, kVelocityStep, msg.vel_up);
  }
};

struct SyncFields {
  template <class Io, class M>
  void operator()(Io& io, M& msg) const {
    io.integer(sync::kReset, msg.reset);
    io.integer(sync::kCycle, msg.cycle);
  }
};

bool consistent(const AdvisoryMsg& msg) {
  const bool alert = msg.action != advisory::kClearOfConflict;
  return msg.vertical_sense == advisory::vertical_sense(msg.action) &&
         msg.horizontal_sense == advisory::horizontal_sense(msg.action) && msg.alert == alert &&
         msg.strength == (alert ? kStandardStrength : 0);
}

struct AdvisoryFields {
  template <class Io, class M>
  void operator()(Io& io, M& msg) const {
    io.integer(adv::kAction, msg.action);
    io.integer(adv::kCycle, msg.cycle);
    io.integer(adv::kVerticalSense, msg.vertical_sense);
    io.integer(adv::kHorizontalSense, msg.horizontal_sense);
    io.integer(adv::kAlert, msg.alert);
    io.integer(adv::kStrength, msg.strength);
    io.integer(adv::kThreatId, msg.threat_id);
    if (io.ok() && !consistent(msg)) {
      io.fail(CodecStatus::kInconsistent);
    }
  }
};

struct QValueFields {
  template <class Io, class M>
  void operator()(Io& io, M& msg) const {
    io.integer(qv::kAction, msg.action);
    io.scaled(qv::kQ, kQStep, msg.q);
    io.integer(qv::kCycleLow, msg.cycle_low);
  }
};

template <class Io, class R>
void status_page_fields(Io& io, std::uint8_t page, R& report) {
  switch (page) {
    case 0:
      io.integer(status::kMode, report.mode);
      io.integer(status::kReason, report.reason);
      io.integer(status::kCycle, report.cycle);
      io.integer(status::kActiveTracks, report.active_tracks);
      return;
    case 1:
      io.integer(status::kLastCycleTime, report.last_cycle_us);
      io.integer(status::kMaxCycleTime, report.max_cycle_us);
      return;
    case 2:
      io.integer(status::kBlobId, report.blob_id);
      io.integer(status::kBlobStatus, report.blob_status);
      io.integer(status::kKernel, report.kernel);
      return;
    case 3:
      io.integer(status::kCycleSlips, report.cycle_slips);
      io.integer(status::kTracksDropped, report.tracks_dropped);
      return;
    default:
      break;
  }
  const std::size_t first = (page - status::kFirstCounterPage) * status::kCountersPerPage;
  for (std::size_t slot = 0; slot < status::kCountersPerPage; ++slot) {
    io.integer(status::kCounterSlots[slot], report.frames[first + slot]);
  }
}

struct StatusFields {
  template <class Io, class M>
  void operator()(Io& io, M& msg) const {
    io.integer(status::kPage, msg.page);
    if (io.ok()) {  // the page exists
      status_page_fields(io, msg.page, msg.report);
    }
  }
};

const MessageInfo& info(MessageKind kind) {
  return kMessages[static_cast<std::size_t>(kind)];
}

template <class M, class Fields>
CodecStatus encode_message(MessageKind kind, const M& msg, Fields fields, Frame& out) {
  Packer packer;
  fields(packer, msg);
  return packer.seal(info(kind), msg.counter, out);
}

template <class M, class Fields>
CodecStatus decode_message(MessageKind kind, const Frame& frame, Fields fields, M& out) {
  Unpacker unpacker(frame);
  if (unpacker.open(info(kind)) != CodecStatus::kOk) {
    return unpacker.finish();
  }
  M msg = out;  // a status page updates only its own fields
  msg.counter = unpacker.counter();
  fields(unpacker, msg);
  const CodecStatus status = unpacker.finish();
  if (status == CodecStatus::kOk) {
    out = msg;
  }
  return status;
}

}  // namespace

const char* to_string(CodecStatus status) {
  switch (status) {
    case CodecStatus::kOk:
      return "ok";
    case CodecStatus::kWrongId:
      return "wrong identifier";
    case CodecStatus::kBadLength:
      return "bad length (DLC)";
    case CodecStatus::kBadCrc:
      return "CRC mismatch";
    case CodecStatus::kOutOfRange:
      return "value out of range";
    case CodecStatus::kReservedBits:
      return "reserved bits set";
    case CodecStatus::kInconsistent:
      return "fields disagree";
  }
  return "unknown codec status";
}

FrameCounter frame_counter_for(CodecStatus status) {
  switch (status) {
    case CodecStatus::kWrongId:
      return FrameCounter::kRejectedUnknownId;
    case CodecStatus::kBadLength:
      return FrameCounter::kRejectedLength;
    case CodecStatus::kBadCrc:
      return FrameCounter::kRejectedCrc;
    case CodecStatus::kReservedBits:
      return FrameCounter::kRejectedReserved;
    case CodecStatus::kOk:
    case CodecStatus::kOutOfRange:
    case CodecStatus::kInconsistent:
      break;
  }
  return FrameCounter::kRejectedRange;
}

std::uint8_t frame_crc(const Frame& frame) {
  const std::array<std::uint8_t, 4> data_id = {
      static_cast<std::uint8_t>(frame.id), static_cast<std::uint8_t>(frame.id >> 8U),
      static_cast<std::uint8_t>(frame.id >> 16U), static_cast<std::uint8_t>(frame.id >> 24U)};
  const std::size_t dlc = frame.dlc < kMaxDataBytes ? frame.dlc : kMaxDataBytes;
  const std::size_t payload = dlc > 1 ? dlc - 1 : 0;
  std::uint8_t crc = crc8_update(kCrc8Init, data_id);
  crc = crc8_update(crc, std::span<const std::uint8_t>(frame.data).subspan(1, payload));
  return static_cast<std::uint8_t>(crc ^ kCrc8XorOut);
}

AdvisoryMsg make_advisory(std::uint32_t cycle, std::uint8_t action, std::uint8_t threat_id) {
  AdvisoryMsg msg;
  msg.cycle = cycle;
  msg.action = action;
  msg.vertical_sense = advisory::vertical_sense(action);
  msg.horizontal_sense = advisory::horizontal_sense(action);
  msg.alert = action != advisory::kClearOfConflict;
  msg.strength = msg.alert ? kStandardStrength : 0;
  msg.threat_id = threat_id;
  return msg;
}

CodecStatus encode(const OwnshipStateMsg& msg, Frame& out) {
  return encode_message(MessageKind::kOwnshipState, msg, OwnshipFields{}, out);
}
CodecStatus encode(const IntruderHposMsg& msg, Frame& out) {
  return encode_message(MessageKind::kIntruderHpos, msg, HposFields{}, out);
}
CodecStatus encode(const IntruderHvelMsg& msg, Frame& out) {
  return encode_message(MessageKind::kIntruderHvel, msg, HvelFields{}, out);
}
CodecStatus encode(const IntruderVertMsg& msg, Frame& out) {
  return encode_message(MessageKind::kIntruderVert, msg, VertFields{}, out);
}
CodecStatus encode(const SyncMsg& msg, Frame& out) {
  return encode_message(MessageKind::kSync, msg, SyncFields{}, out);
}
CodecStatus encode(const AdvisoryMsg& msg, Frame& out) {
  return encode_message(MessageKind::kAdvisory, msg, AdvisoryFields{}, out);
}
CodecStatus encode(const QValueMsg& msg, Frame& out) {
  return encode_message(MessageKind::kQValues, msg, QValueFields{}, out);
}
CodecStatus encode(const StatusMsg& msg, Frame& out) {
  return encode_message(MessageKind::kStatus, msg, StatusFields{}, out);
}

CodecStatus decode(const Frame& frame, OwnshipStateMsg& out) {
  return decode_message(MessageKind::kOwnshipState, frame, OwnshipFields{}, out);
}
CodecStatus decode(const Frame& frame, IntruderHposMsg& out) {
  return decode_message(MessageKind::kIntruderHpos, frame, HposFields{}, out);
}
CodecStatus decode(const Frame& frame, IntruderHvelMsg& out) {
  return decode_message(MessageKind::kIntruderHvel, frame, HvelFields{}, out);
}
CodecStatus decode(const Frame& frame, IntruderVertMsg& out) {
  return decode_message(MessageKind::kIntruderVert, frame, VertFields{}, out);
}
CodecStatus decode(const Frame& frame, SyncMsg& out) {
  return decode_message(MessageKind::kSync, frame, SyncFields{}, out);
}
CodecStatus decode(const Frame& frame, AdvisoryMsg& out) {
  return decode_message(MessageKind::kAdvisory, frame, AdvisoryFields{}, out);
}
CodecStatus decode(const Frame& frame, QValueMsg& out) {
  return decode_message(MessageKind::kQValues, frame, QValueFields{}, out);
}
CodecStatus decode(const Frame& frame, StatusMsg& out) {
  return decode_message(MessageKind::kStatus, frame, StatusFields{}, out);
}

}  // namespace acas::can
