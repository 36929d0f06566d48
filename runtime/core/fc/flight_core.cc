#include "runtime/core/fc/flight_core.h"

#include <algorithm>
#include <cstring>

#include "runtime/core/can/codec.h"
#include "runtime/core/lookahead/lookahead.h"
#include "runtime/core/threat/multi_threat.h"
#include "runtime/core/tracks/frame_check.h"

namespace acas::fc {

namespace {

constexpr std::size_t kFeatures = obs::kFeatureCount;
constexpr std::size_t kActions = advisory::kActionCount;

std::uint8_t next_counter(std::uint8_t counter) {
  return static_cast<std::uint8_t>((counter + 1U) % can::kCounterModulo);
}

std::uint16_t saturate16(std::uint32_t value) {
  return static_cast<std::uint16_t>(std::min<std::uint32_t>(value, UINT16_MAX));
}

// Reasons under which DEGRADED still advises: the inputs that remain are valid.
bool advises_when_degraded(can::StatusReason reason) {
  return reason == can::StatusReason::kTrackDropped ||
         reason == can::StatusReason::kTrackTableFull || reason == can::StatusReason::kBusError ||
         reason == can::StatusReason::kCycleSlip;
}

}  // namespace

const char* to_string(TimingMode mode) {
  switch (mode) {
    case TimingMode::kRealtime:
      return "realtime";
    case TimingMode::kSync:
      return "sync";
  }
  return "unknown";
}

bool parse_timing_mode(const char* text, TimingMode* mode) {
  if (text == nullptr || mode == nullptr) {
    return false;
  }
  for (const TimingMode m : {TimingMode::kRealtime, TimingMode::kSync}) {
    if (std::strcmp(text, to_string(m)) == 0) {
      *mode = m;
      return true;
    }
  }
  return false;
}

const char* to_string(CoreStatus status) {
  switch (status) {
    case CoreStatus::kOk:
      return "ok";
    case CoreStatus::kBadConfig:
      return "configuration out of range";
  }
  return "unknown";
}

const char* to_string(FrameResult result) {
  switch (result) {
    case FrameResult::kAccepted:
      return "accepted";
    case FrameResult::kRejected:
      return "rejected";
    case FrameResult::kIgnored:
      return "ignored";
    case FrameResult::kRunCycle:
      return "run cycle";
  }
  return "unknown";
}

CoreStatus FlightCore::configure(const CoreConfig& config) {
  if (config.ownship_max_age_cycles > kMaxOwnshipAgeCycles || config.degraded_hold_cycles < 1 ||
      config.degraded_hold_cycles > kMaxHoldCycles ||
      config.tracks.coast_cycles > tracks::kMaxCoastCycles) {
    return CoreStatus::kBadConfig;
  }
  s_ = State{};
  if (s_.tracks.configure(config.tracks) != tracks::TrackStatus::kOk) {
    return CoreStatus::kBadConfig;
  }
  config_ = config;
  assess();
  return CoreStatus::kOk;
}

blob::BlobStatus FlightCore::load_blob(std::span<const std::uint8_t> blob,
                                       const blob::TrustedKeys& trusted,
                                       const mlp::KernelOps& kernel, std::span<std::byte> arena) {
  armed_ = false;
  load_attempted_ = true;
  blob_id_ = 0;
  kernel_ = kernel.id;
  blob::BlobStatus status = loader_.load(blob, trusted, obs::kObservationVersion, kernel, arena);
  if (status == blob::BlobStatus::kOk &&
      (loader_.engine().input_dim() != kFeatures || loader_.engine().output_dim() != kActions)) {
    status = blob::BlobStatus::kObservationMismatch;
  }
  blob_status_ = status;
  if (status != blob::BlobStatus::kOk) {
    blob_reason_ = can::StatusReason::kBlobRejected;
    assess();
    return status;
  }
  const blob::Digest& digest = loader_.digest();
  blob_id_ = static_cast<std::uint32_t>(digest[0]) << 24U |
             static_cast<std::uint32_t>(digest[1]) << 16U |
             static_cast<std::uint32_t>(digest[2]) << 8U | static_cast<std::uint32_t>(digest[3]);
  blob_reason_ = can::StatusReason::kNone;
  armed_ = true;
  assess();
  return status;
}

void FlightCore::blob_missing() {
  if (!armed_) {
    load_attempted_ = true;
    blob_reason_ = can::StatusReason::kNoBlob;
    blob_status_ = blob::BlobStatus::kOk;
    assess();
  }
}

void FlightCore::blob_refused(blob::BlobStatus status) {
  if (!armed_) {
    load_attempted_ = true;
    blob_reason_ = can::StatusReason::kBlobRejected;
    blob_status_ = status;
    assess();
  }
}

FrameResult FlightCore::on_frame(const can::Frame& frame) {
  switch (can::classify(frame.id)) {
    case can::MessageKind::kOwnshipState:
      return on_ownship(frame);
    case can::MessageKind::kSync:
      return on_sync(frame);
    case can::MessageKind::kIntruderHpos:
    case can::MessageKind::kIntruderHvel:
    case can::MessageKind::kIntruderVert:
      return s_.tracks.receive(frame, s_.counts) == tracks::TrackEvent::kRejected
                 ? FrameResult::kRejected
                 : FrameResult::kAccepted;
    default:
      // Our own outputs looped back, or an identifier that is no message: not an input.
      s_.counts.count(can::FrameCounter::kRejectedUnknownId);
      return FrameResult::kRejected;
  }
}

FrameResult FlightCore::on_ownship(const can::Frame& frame) {
  can::OwnshipStateMsg m;
  if (!tracks::accept_frame(frame, m, s_.checks[kOwnshipSource], s_.counts)) {
    return FrameResult::kRejected;
  }
  s_.heard[kOwnshipSource] = true;
  s_.ownship = Ownship{true, m.nav_valid, {m.vel_north, m.vel_east, m.vel_up}, s_.cycle_index + 1};
  return FrameResult::kAccepted;
}

FrameResult FlightCore::on_sync(const can::Frame& frame) {
  can::SyncMsg m;
  if (!tracks::accept_frame(frame, m, s_.checks[kSyncSource], s_.counts)) {
    return FrameResult::kRejected;
  }
  s_.heard[kSyncSource] = true;
  if (config_.timing != TimingMode::kSync) {
    return FrameResult::kIgnored;
  }
  s_.sync_cycle = m.cycle;
  if (m.reset) {
    // The frames since the last cycle are the new scenario's first: keep those, forget the rest.
    s_.tracks.keep_fresh();
    if (s_.ownship.since_cycle != s_.cycle_index + 1) {
      s_.ownship = Ownship{};
    }
    s_.advisory.reset();
  }
  return FrameResult::kRunCycle;
}

void FlightCore::link_restored() {
  for (can::CounterCheck& check : s_.checks) {
    check.reset();
  }
  s_.tracks.reset_counter_checks();
}

void FlightCore::begin_cycle() {
  s_.cycles_run += s_.cycles_run == UINT32_MAX ? 0U : 1U;
  ++s_.cycle_index;
  s_.answer_cycle = config_.timing == TimingMode::kSync ? s_.sync_cycle : s_.cycles_run;
  for (std::size_t k = 0; k < kSourceCount; ++k) {
    if (!s_.heard[k]) {
      s_.checks[k].reset();  // silent for a whole cycle: its sender may have restarted
    }
    s_.heard[k] = false;
  }
  const std::size_t dropped = s_.tracks.begin_cycle(s_.counts);
  note_events(dropped);
  s_.threat_count = s_.tracks.usable(threats_);
}

void FlightCore::note_events(std::size_t dropped) {
  for (std::uint32_t& hold : s_.hold) {
    hold -= hold > 0 ? 1U : 0U;
  }
  const std::uint32_t hold = config_.degraded_hold_cycles;
  const PlatformHealth& now = s_.health;
  const PlatformHealth& before = s_.seen_health;
  if (dropped > 0) {
    s_.hold[kDropEvent] = hold;
  }
  if (s_.tracks.refused() != s_.seen_refused) {
    s_.hold[kFullEvent] = hold;
  }
  if (now.bus_errors != before.bus_errors || now.rx_overruns != before.rx_overruns) {
    s_.hold[kBusEvent] = hold;
  }
  if (now.cycle_slips != before.cycle_slips) {
    s_.hold[kSlipEvent] = hold;
  }
  s_.seen_refused = s_.tracks.refused();
  s_.seen_health = now;
}

void FlightCore::assess() {
  using can::Mode;
  using can::StatusReason;
  Mode mode = Mode::kDegraded;
  StatusReason reason = StatusReason::kNone;
  const Ownship& own = s_.ownship;
  if (!armed_) {
    mode = load_attempted_ ? Mode::kFault : Mode::kInit;
    reason = blob_reason_;
  } else if (!s_.health.link_up) {
    reason = StatusReason::kInterfaceDown;
  } else if (!own.seen || s_.cycle_index - own.since_cycle > config_.ownship_max_age_cycles) {
    reason = StatusReason::kNoOwnship;
  } else if (!own.nav_valid) {
    reason = StatusReason::kOwnshipInvalid;
  } else if (s_.hold[kDropEvent] > 0) {
    reason = StatusReason::kTrackDropped;
  } else if (s_.hold[kFullEvent] > 0) {
    reason = StatusReason::kTrackTableFull;
  } else if (s_.hold[kBusEvent] > 0) {
    reason = StatusReason::kBusError;
  } else if (s_.hold[kSlipEvent] > 0) {
    reason = StatusReason::kCycleSlip;
  } else {
    mode = Mode::kArmed;
  }
  s_.report.mode = mode;
  s_.report.reason = reason;
  s_.report.blob_id = blob_id_;
  s_.report.blob_status = blob_status_;
  s_.report.kernel = kernel_;
}

std::span<const can::Frame> FlightCore::run_cycle() {
  begin_cycle();
  assess();
  advisory_frame_count_ = 0;
  CycleResult& last = s_.last;
  last = CycleResult{};
  last.cycle = s_.answer_cycle;
  const can::StatusReason reason = s_.report.reason;
  const bool may_advise = s_.report.mode == can::Mode::kArmed ||
                          (s_.report.mode == can::Mode::kDegraded && advises_when_degraded(reason));
  if (may_advise) {
    if (s_.threat_count == 0 || advise()) {
      last.advised = true;
      s_.advisory.update(last.action);
      emit_advisory();
      if (s_.threat_count > 0) {
        emit_qvalues();
      }
    } else {
      s_.report.mode = can::Mode::kFault;
      s_.report.reason = can::StatusReason::kInferenceError;
    }
  }
  last.mode = s_.report.mode;
  last.reason = s_.report.reason;
  return {advisory_frames_.data(), advisory_frame_count_};
}

bool FlightCore::advise() {
  const std::size_t n = s_.threat_count;
  const std::uint8_t horizon = loader_.header().lookahead_s;
  const std::size_t per_intruder = lookahead::rows_per_intruder(horizon);
  const std::size_t rows = n * per_intruder;
  const std::size_t row_floats = per_intruder * kFeatures;
  for (std::size_t i = 0; i < n; ++i) {
    const std::span<float> out = std::span(observations_).subspan(i * row_floats, row_floats);
    if (lookahead::build_rows(s_.ownship.state, threats_[i].state, s_.advisory, horizon, out) !=
        obs::ObsStatus::kOk) {
      return false;
    }
  }
  mlp::Engine& engine = loader_.engine();
  const std::span<float> q = std::span(q_).first(rows * kActions);
  if (engine.infer(std::span(observations_).first(rows * kFeatures), rows, q) !=
      mlp::EngineStatus::kOk) {
    return false;
  }
  threat::Choice choice;
  if (threat::choose(q, rows, engine.rule(), combined_, choice) != threat::ThreatStatus::kOk) {
    return false;
  }
  s_.last.action = choice.action;
  s_.last.threat_id = threats_[choice.threat / per_intruder].id;
  s_.last.threats = static_cast<std::uint8_t>(n);
  return true;
}

template <typename Message>
bool FlightCore::encode_frame(const Message& msg, can::Frame& out, std::uint8_t& counter) {
  Message m = msg;
  m.counter = counter;
  if (can::encode(m, out) != can::CodecStatus::kOk) {
    s_.encode_failures += s_.encode_failures == UINT32_MAX ? 0U : 1U;
    return false;
  }
  counter = next_counter(counter);
  return true;
}

void FlightCore::emit_advisory() {
  const can::AdvisoryMsg msg =
      can::make_advisory(s_.answer_cycle, s_.last.action, s_.last.threat_id);
  if (encode_frame(msg, advisory_frames_[advisory_frame_count_], s_.advisory_counter)) {
    ++advisory_frame_count_;
  }
}

void FlightCore::emit_qvalues() {
  for (std::size_t a = 0; a < kActions; ++a) {
    can::QValueMsg msg;
    msg.action = static_cast<std::uint8_t>(a);
    msg.cycle_low = static_cast<std::uint16_t>(s_.answer_cycle & 0xFFFFU);
    // Diagnostics only: a value beyond the bus range is shown at the range's end.
    msg.q = std::clamp(combined_[a], -can::kMaxAbsQ, can::kMaxAbsQ);
    if (encode_frame(msg, advisory_frames_[advisory_frame_count_], s_.qvalues_counter)) {
      ++advisory_frame_count_;
    }
  }
}

std::span<const can::Frame> FlightCore::close_cycle(std::uint32_t compute_us) {
  can::StatusReport& r = s_.report;
  r.last_cycle_us = std::min(compute_us, can::kMaxCycleTimeUs);
  r.max_cycle_us = std::max(r.max_cycle_us, r.last_cycle_us);
  return emit_status();
}

std::span<const can::Frame> FlightCore::heartbeat() {
  assess();
  return emit_status();
}

void FlightCore::fill_counters() {
  using can::FrameCounter;
  can::StatusReport& r = s_.report;
  const PlatformHealth& h = s_.health;
  r.frames = s_.counts.all();
  const auto add = [&r](FrameCounter counter, std::uint32_t value) {
    std::uint16_t& c = r.frame_count(counter);
    c = tracks::saturating_add16(c, value);
  };
  add(FrameCounter::kRejectedFormat, h.rejected_format);
  add(FrameCounter::kRejectedUnknownId, h.rejected_unknown_id);
  add(FrameCounter::kBusErrors, h.bus_errors);
  add(FrameCounter::kTxFailures, h.tx_failures);
  add(FrameCounter::kTxFailures, s_.encode_failures);
  add(FrameCounter::kRxOverruns, h.rx_overruns);
}

std::span<const can::Frame> FlightCore::emit_status() {
  can::StatusReport& r = s_.report;
  r.cycle = s_.answer_cycle;
  r.active_tracks = static_cast<std::uint8_t>(s_.threat_count);
  r.cycle_slips = s_.health.cycle_slips;
  r.tracks_dropped = saturate16(s_.tracks.dropped());
  fill_counters();
  std::size_t n = 0;
  for (std::uint8_t page = 0; page < can::kStatusPageCount; ++page) {
    can::StatusMsg msg;
    msg.page = page;
    msg.report = r;
    if (encode_frame(msg, status_frames_[n], s_.status_counter)) {
      ++n;
    }
  }
  return {status_frames_.data(), n};
}

}  // namespace acas::fc
