// libFuzzer target: the flight core (CAN decoder, rolling-counter checks, track table, cycle,
// outputs) fed a frame sequence that the input describes: mostly frames the codec encodes from
// the input's values and counters (so that cycles run on tracks the table accepts), some with a
// flipped bit, some re-sealed after a change of value, some raw bytes, and SYNCs that run
// cycles. Beyond no crash and no sanitizer report, it checks on every frame and cycle:
//   - a frame the codec refuses is refused by the core;
//   - no advisory names a track that no accepted frame carried, and none alerts without an
//     accepted ownship state (a frame that failed its CRC or counter check is never used);
//   - the track table stays within its capacity;
//   - every frame the core sends (advisory, Q-values, every STATUS page) decodes.
// A violated invariant aborts (__builtin_trap), which libFuzzer reports as a crash.
#include <array>
#include <bitset>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <vector>

#include "offline/export/blob_writer.h"
#include "offline/export/signing_key.h"
#include "runtime/core/can/codec.h"
#include "runtime/core/config/capacities.h"
#include "runtime/core/fc/flight_core.h"
#include "runtime/core/mlp/kernel.h"
#include "tools/harness/random_network.h"

namespace {

using namespace acas;

void check(bool invariant) {
  if (!invariant) {
    __builtin_trap();
  }
}

// The input, read front to back; zeros once it is used up.
class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool done() const { return at_ >= size_; }
  std::uint8_t byte() { return at_ < size_ ? data_[at_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(byte() | (byte() << 8)); }
  // A value in [-limit, limit] on a 16-bit grid.
  float within(float limit) { return (static_cast<float>(u16()) / 65535.0F * 2.0F - 1.0F) * limit; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

struct Armed {
  std::unique_ptr<fc::FlightCore> core = std::make_unique<fc::FlightCore>();
  std::vector<std::uint8_t> blob;
  blob::TrustedKeys trusted;
  std::vector<std::byte> arena = std::vector<std::byte>(config::kArenaBytes);
};

// One small network at the observation contract, signed and armed once for the whole run.
Armed& armed() {
  static Armed* a = [] {
    auto* made = new Armed;
    offline::QuantizedModel model = harness::random_network({obs::kFeatureCount, 16, 16, 9}, 7);
    model.observation_version = obs::kObservationVersion;
    const offline::SigningKey key = offline::generate_signing_key();
    offline::BlobContents contents;
    contents.model = &model;
    contents.golden_inputs.assign(obs::kFeatureCount, 0.25F);
    contents.manifest_json = "{}";
    made->blob = offline::write_blob(contents, key);
    made->trusted.keys[0] = key.public_key;
    made->trusted.count = 1;
    check(made->core->load_blob(made->blob, made->trusted,
                                *mlp::kernel_ops(mlp::KernelId::kReference),
                                made->arena) == blob::BlobStatus::kOk);
    return made;
  }();
  return *a;
}

// Whether the codec accepts `frame` as the message its identifier names.
bool codec_accepts(const can::Frame& frame) {
  switch (can::classify(frame.id)) {
    case can::MessageKind::kOwnshipState: {
      can::OwnshipStateMsg m;
      return can::decode(frame, m) == can::CodecStatus::kOk;
    }
    case can::MessageKind::kIntruderHpos: {
      can::IntruderHposMsg m;
      return can::decode(frame, m) == can::CodecStatus::kOk;
    }
    case can::MessageKind::kIntruderHvel: {
      can::IntruderHvelMsg m;
      return can::decode(frame, m) == can::CodecStatus::kOk;
    }
    case can::MessageKind::kIntruderVert: {
      can::IntruderVertMsg m;
      return can::decode(frame, m) == can::CodecStatus::kOk;
    }
    case can::MessageKind::kSync: {
      can::SyncMsg m;
      return can::decode(frame, m) == can::CodecStatus::kOk;
    }
    default:
      return false;
  }
}

// A frame of one of the five inputs, encoded from the input's values (false: the values were
// out of range, which the codec refuses to encode).
bool encoded_frame(Input& in, std::uint8_t kind, can::Frame& out) {
  const std::uint8_t counter = in.byte() % can::kCounterModulo;
  const std::uint8_t sequence = in.byte() % can::kSequenceModulo;
  const std::uint8_t track = in.byte() % 8;  // a few ids, so that parts join
  switch (kind % 5) {
    case 0:
      return can::encode(can::OwnshipStateMsg{counter, (in.byte() & 1U) != 0, in.within(400.0F),
                                              in.within(400.0F), in.within(50.0F)},
                         out) == can::CodecStatus::kOk;
    case 1:
      return can::encode(can::IntruderHposMsg{counter, sequence, track, in.within(20000.0F),
                                              in.within(20000.0F)},
                         out) == can::CodecStatus::kOk;
    case 2:
      return can::encode(can::IntruderHvelMsg{counter, sequence, track, in.within(400.0F),
                                              in.within(400.0F)},
                         out) == can::CodecStatus::kOk;
    case 3:
      return can::encode(can::IntruderVertMsg{counter, sequence, track, in.within(3000.0F),
                                              in.within(50.0F)},
                         out) == can::CodecStatus::kOk;
    default:
      return can::encode(can::SyncMsg{counter, (in.byte() & 1U) != 0, in.u16()}, out) ==
             can::CodecStatus::kOk;
  }
}

void check_outputs(std::span<const can::Frame> frames) {
  for (const can::Frame& f : frames) {
    switch (can::classify(f.id)) {
      case can::MessageKind::kAdvisory: {
        can::AdvisoryMsg m;
        check(can::decode(f, m) == can::CodecStatus::kOk);
        break;
      }
      case can::MessageKind::kQValues: {
        can::QValueMsg m;
        check(can::decode(f, m) == can::CodecStatus::kOk);
        break;
      }
      case can::MessageKind::kStatus: {
        can::StatusMsg m;
        check(can::decode(f, m) == can::CodecStatus::kOk);
        break;
      }
      default:
        check(false);  // the core sends nothing else
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Armed& a = armed();
  fc::FlightCore& core = *a.core;
  fc::CoreConfig config;
  config.timing = fc::TimingMode::kSync;
  check(core.configure(config) == fc::CoreStatus::kOk);
  Input in(data, size);
  std::bitset<256> carried;  // track ids of frames the core accepted
  bool ownship_accepted = false;
  std::uint32_t compute_us = 0;
  for (int frames = 0; !in.done() && frames < 4096; ++frames) {
    const std::uint8_t op = in.byte();
    can::Frame frame;
    const std::uint8_t kind = op >> 3;
    switch (op & 7U) {
      case 0:
      case 1:
      case 2:
      case 3:  // a frame as its sender encodes it
        if (!encoded_frame(in, kind, frame)) {
          continue;
        }
        break;
      case 4:  // a bit flipped on the wire
        if (!encoded_frame(in, kind, frame)) {
          continue;
        }
        frame.data[in.byte() % 8] ^= static_cast<std::uint8_t>(1U << (in.byte() % 8));
        break;
      case 5:  // a byte changed and the CRC made to match: range, reserved bits, counter
        if (!encoded_frame(in, kind, frame)) {
          continue;
        }
        frame.data[1 + in.byte() % 7] = in.byte();
        frame.data[0] = can::frame_crc(frame);
        break;
      case 6: {  // raw: any identifier near ours, any length and bytes
        static constexpr std::array<std::uint32_t, 4> kNear = {
            can::kOwnshipStateId, can::kIntruderHposId, can::kSyncId, can::kAdvisoryId};
        frame.id = kNear[in.byte() % kNear.size()] ^ (in.byte() & 0x3U);
        frame.dlc = static_cast<std::uint8_t>(in.byte() % 16);
        for (std::uint8_t& b : frame.data) {
          b = in.byte();
        }
        break;
      }
      default: {  // the cycle's platform health changes
        fc::PlatformHealth health;
        health.link_up = (in.byte() & 3U) != 0;
        core.set_platform_health(health);
        compute_us = in.u16();
        continue;
      }
    }
    const fc::FrameResult result = core.on_frame(frame);
    if (!codec_accepts(frame)) {
      check(result == fc::FrameResult::kRejected);
      continue;
    }
    if (result == fc::FrameResult::kRejected) {
      continue;
    }
    const can::MessageKind k = can::classify(frame.id);
    if (k == can::MessageKind::kOwnshipState) {
      ownship_accepted = true;
    } else if (k != can::MessageKind::kSync) {
      carried.set(frame.data[2]);  // TrackId, byte 2 of every INTRUDER_* frame
    }
    if (result == fc::FrameResult::kRunCycle) {
      const std::span<const can::Frame> out = core.run_cycle();
      check_outputs(out);
      const fc::CycleResult& last = core.last_cycle();
      if (last.advised && last.action != advisory::kClearOfConflict) {
        check(ownship_accepted);
        check(last.threat_id != can::kNoThreat && carried.test(last.threat_id));
      }
      check(last.threats <= config::kMaxIntruders);
      check(core.track_table().slots_in_use() <= config::kMaxIntruders);
      check_outputs(core.close_cycle(compute_us));
      check(core.status().active_tracks <= config::kMaxIntruders);
    }
  }
  check_outputs(core.heartbeat());
  return 0;
}
