// The flight core: everything the advisory unit decides, and no I/O (F Prime's split). The
// platform pushes in what it receives (frames, the blob bytes, its own health) and asks for a
// cycle; the core returns the frames to send. All storage is fixed and inside this object, except
// the engine's arena, which the caller gives to load_blob and keeps alive. README.md here defines
// the modes, the reasons, the timing and the order of a cycle; schemas/can.md is the contract on
// the bus.
//
// A cycle is two calls, so that the status frames carry the time of the cycle they close:
//   run_cycle()          -> ADVISORY and its QVALUES (or nothing, when no advisory may be given)
//   close_cycle(time_us) -> the 8 STATUS pages (always)
// In real-time mode the platform runs a cycle per timer tick; in sync mode per accepted SYNC
// (on_frame returns kRunCycle), and heartbeat() sends the STATUS pages when no SYNC came for a
// whole timer period.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "runtime/core/advisory/advisory_state.h"
#include "runtime/core/blob/blob_loader.h"
#include "runtime/core/can/counter_check.h"
#include "runtime/core/can/frame.h"
#include "runtime/core/can/messages.h"
#include "runtime/core/config/capacities.h"
#include "runtime/core/obs/observation.h"
#include "runtime/core/tracks/frame_counts.h"
#include "runtime/core/tracks/track_table.h"

namespace acas::fc {

enum class TimingMode : std::uint8_t {
  kRealtime,  // a cycle per 1 Hz timer tick; SYNC is ignored
  kSync,      // a cycle per SYNC frame (faster-than-real-time runs)
};
const char* to_string(TimingMode mode);  // "realtime", "sync"
bool parse_timing_mode(const char* text, TimingMode* mode);

// Frames one cycle sends at most: ADVISORY and nine QVALUES; then the STATUS pages.
inline constexpr std::size_t kMaxAdvisoryFrames = 1 + advisory::kActionCount;
inline constexpr std::size_t kStatusFrames = can::kStatusPageCount;
// Limits of the configurable cycle counts (README.md, "Configuration").
inline constexpr std::uint32_t kMaxOwnshipAgeCycles = 10;
inline constexpr std::uint32_t kMaxHoldCycles = 600;

struct CoreConfig {
  TimingMode timing = TimingMode::kRealtime;
  tracks::TrackConfig tracks;
  // OWNSHIP_STATE is current while the last one accepted is at most this many cycles old (0: it
  // must have arrived since the previous cycle).
  std::uint32_t ownship_max_age_cycles = 1;
  // Cycles DEGRADED lasts after a dropped track, a full table, a bus error or a cycle slip
  // (at least 1: the cycle that saw it).
  std::uint32_t degraded_hold_cycles = 10;
};

enum class CoreStatus : std::uint8_t { kOk, kBadConfig };
const char* to_string(CoreStatus status);

enum class FrameResult : std::uint8_t {
  kAccepted,  // stored (ownship, a track part)
  kRejected,  // refused and counted (STATUS pages 4..7)
  kIgnored,   // a valid SYNC in real-time mode
  kRunCycle,  // sync mode: a valid SYNC; run_cycle() now answers it
};
const char* to_string(FrameResult result);

// What the platform knows and the core reports: totals since start; the core sees a change as an
// event (README.md, "Modes and reasons").
struct PlatformHealth {
  bool link_up = true;
  std::uint32_t cycle_slips = 0;
  std::uint32_t bus_errors = 0;  // controller error frames
  std::uint32_t rx_overruns = 0;
  std::uint32_t tx_failures = 0;          // frames the transport could not send
  std::uint32_t rejected_format = 0;      // refused by the transport: standard, remote, FD, length
  std::uint32_t rejected_unknown_id = 0;  // refused by the transport's receive filter
};

// The outcome of the last cycle, for logs, tests and the host tools.
struct CycleResult {
  std::uint32_t cycle = 0;
  bool advised = false;  // an ADVISORY went out
  std::uint8_t action = advisory::kClearOfConflict;
  std::uint8_t threat_id = can::kNoThreat;
  std::uint8_t threats = 0;  // tracks that went through the network
  can::Mode mode = can::Mode::kInit;
  can::StatusReason reason = can::StatusReason::kStarting;
};

class FlightCore {
 public:
  // Takes the configuration and starts over: no tracks, no ownship, no advisory state, counters
  // zero, mode INIT. The engine stays as it is (armed or not).
  CoreStatus configure(const CoreConfig& config);

  // Verifies and arms `blob` (blob::Loader) on `kernel` in `arena`, which must stay alive and
  // unused by anything else while the core flies. Anything but a blob the loader arms and whose
  // network takes the 25-feature observation and gives 9 outputs leaves the core in FAULT with
  // the reason (kBlobRejected, and the status in the STATUS blob page). A failed load disarms.
  blob::BlobStatus load_blob(std::span<const std::uint8_t> blob, const blob::TrustedKeys& trusted,
                             const mlp::KernelOps& kernel, std::span<std::byte> arena);
  // The platform could not produce a blob: no file (kNoBlob), or a file it refused before the
  // loader saw it (kBlobRejected with `status`). Ignored while armed.
  void blob_missing();
  void blob_refused(blob::BlobStatus status);
  bool armed() const { return armed_; }

  FrameResult on_frame(const can::Frame& frame);
  void set_platform_health(const PlatformHealth& health) { s_.health = health; }
  // The link came back after it was lost: every rolling-counter check starts over.
  void link_restored();

  std::span<const can::Frame> run_cycle();
  std::span<const can::Frame> close_cycle(std::uint32_t compute_us);
  std::span<const can::Frame> heartbeat();

  const can::StatusReport& status() const { return s_.report; }
  const CycleResult& last_cycle() const { return s_.last; }
  const tracks::TrackTable& track_table() const { return s_.tracks; }
  const advisory::AdvisoryState& advisory_state() const { return s_.advisory; }

 private:
  enum Source : std::uint8_t { kOwnshipSource, kSyncSource, kSourceCount };
  enum Event : std::uint8_t { kDropEvent, kFullEvent, kBusEvent, kSlipEvent, kEventCount };

  struct Ownship {
    bool seen = false;
    bool nav_valid = false;
    obs::OwnshipState state;
    std::uint32_t since_cycle = 0;  // the first cycle that uses it
  };

  // Everything configure() starts over; the blob and the engine live outside it.
  struct State {
    tracks::TrackTable tracks;
    tracks::FrameCounts counts;
    std::array<can::CounterCheck, kSourceCount> checks{};
    std::array<bool, kSourceCount> heard{};  // a valid frame since the last cycle began
    Ownship ownship;
    advisory::AdvisoryState advisory;
    PlatformHealth health;
    PlatformHealth seen_health;  // the totals at the last cycle: a change is an event
    std::uint32_t seen_refused = 0;
    std::array<std::uint32_t, kEventCount> hold{};  // cycles of DEGRADED left per event
    std::uint32_t cycles_run = 0;
    std::uint32_t cycle_index = 0;   // of the cycle begun last, for ages
    std::uint32_t sync_cycle = 0;    // what the last valid SYNC asked for
    std::uint32_t answer_cycle = 0;  // the number ADVISORY and STATUS carry
    std::size_t threat_count = 0;    // usable tracks in this cycle
    can::StatusReport report;
    CycleResult last;
    std::uint8_t advisory_counter = 0;
    std::uint8_t qvalues_counter = 0;
    std::uint8_t status_counter = 0;
    std::uint32_t encode_failures = 0;
  };

  FrameResult on_ownship(const can::Frame& frame);
  FrameResult on_sync(const can::Frame& frame);
  void begin_cycle();
  void note_events(std::size_t dropped);
  void assess();  // mode and reason from what is known now
  // Observations (with the blob's look-ahead, two rows per intruder), one batched inference, the
  // multi-threat rule over all rows; false on any refusal.
  bool advise();
  void emit_advisory();
  void emit_qvalues();
  std::span<const can::Frame> emit_status();
  void fill_counters();
  // Encodes into `out`; a frame the codec refuses is counted and not sent.
  template <typename Message>
  bool encode_frame(const Message& msg, can::Frame& out, std::uint8_t& counter);

  CoreConfig config_;
  blob::Loader loader_;
  bool armed_ = false;
  bool load_attempted_ = false;
  can::StatusReason blob_reason_ = can::StatusReason::kStarting;
  blob::BlobStatus blob_status_ = blob::BlobStatus::kOk;
  std::uint32_t blob_id_ = 0;
  mlp::KernelId kernel_ = mlp::KernelId::kReference;

  State s_;
  // Per-cycle scratch, rewritten by every cycle.
  std::array<tracks::UsableTrack, config::kMaxIntruders> threats_{};
  static constexpr std::size_t kMaxRows = config::kMaxIntruders * config::kMaxRowsPerIntruder;
  std::array<float, kMaxRows * obs::kFeatureCount> observations_{};
  std::array<float, kMaxRows * advisory::kActionCount> q_{};
  std::array<float, advisory::kActionCount> combined_{};
  std::array<can::Frame, kMaxAdvisoryFrames> advisory_frames_{};
  std::size_t advisory_frame_count_ = 0;
  std::array<can::Frame, kStatusFrames> status_frames_{};
};

}  // namespace acas::fc
