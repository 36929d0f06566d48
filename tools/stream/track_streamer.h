// The track streamer: plays an encounter set to a flight computer as CAN traffic and reads its
// advisories back (README.md here describes the cycle protocol). Each cycle it sends the ownship
// state and the intruder's track update, with the values EncounterRun::ownship_bus() and
// intruder_bus() give (what the offline evaluator's policy observes), then in sync mode SYNC(k)
// and waits for ADVISORY(k); in real-time mode it paces the cycles with a 1 Hz CycleTimer and takes
// the advisory the flight computer sends within the second.
//
// Closed loop, the advisory flies the simulated ownship; open loop, the ownship keeps to its own
// commands (the flight computer still feeds its advisories back into its observations). Either
// way the encounters advance through offline::fly_step / record_step / finish_outcome, exactly as
// `acas eval` advances them, so that outcomes, metrics and traces compare with the evaluator's.
//
// Nothing from the bus is trusted: every frame is decoded by the codec (CRC, ranges, consistency)
// and its rolling counter checked; rejected frames are counted by reason. A cycle without its
// advisory is reported with the flight computer's last STATUS mode and reason, the encounter is
// abandoned (its outcome is not counted), and the run goes on with the next one.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "offline/eval/evaluate.h"
#include "offline/sim/closed_loop.h"
#include "offline/sim/encounter.h"
#include "runtime/core/can/messages.h"
#include "runtime/platform/linux/cycle_timer.h"
#include "runtime/platform/linux/frame_transport.h"

namespace acas::offline {

// A source silent this long (over two heartbeats) restarts its rolling counter check, as
// counter_check.h asks after a source fell silent (the streamer; `acas decode` on a log).
inline constexpr std::chrono::milliseconds kSourceSilence{2500};

enum class StreamMode : std::uint8_t { kSync, kRealtime };
const char* to_string(StreamMode mode);                       // "sync", "realtime"
StreamMode stream_mode_from_string(const std::string& name);  // throws std::invalid_argument

// What the streamer knows of one cycle once it is over, for a live display.
struct CycleView {
  std::size_t encounter_index = 0;
  std::uint64_t encounter_id = 0;
  std::uint32_t t = 0;       // s since the encounter started
  std::uint32_t cycle = 0;   // sync: the SYNC cycle sent; real time: the streamer's cycle count
  double range_ft = 0.0;     // horizontal, as sent
  double vertical_ft = 0.0;  // intruder minus ownship altitude, as sent
  std::optional<can::AdvisoryMsg> advisory;                      // empty: none came
  std::array<std::optional<float>, advisory::kActionCount> q{};  // QVALUES received for it
  std::optional<can::Mode> mode;  // the flight computer's last STATUS, if any came yet
  can::StatusReason reason = can::StatusReason::kNone;
};

// A cycle that got no advisory.
struct MissingAdvisory {
  std::size_t encounter_index = 0;
  std::uint64_t encounter_id = 0;
  std::uint32_t t = 0;
  std::uint32_t cycle = 0;
  std::string why;                // "no ADVISORY(12) within 2000 ms", "send OWNSHIP_STATE: ..."
  std::optional<can::Mode> mode;  // the last STATUS before it (none: no STATUS received)
  can::StatusReason reason = can::StatusReason::kNone;
};

struct StreamOptions {
  DynamicsConfig dynamics;
  NmacConfig nmac;
  bool closed_loop = false;
  StreamMode mode = StreamMode::kSync;
  // Sync: the longest wait for ADVISORY(k) after SYNC(k), and then for its QVALUES.
  std::chrono::milliseconds timeout{2000};
  // Before the first cycle: the longest wait for a STATUS that is not INIT (the flight computer
  // verifying its blob). The run starts anyway when it passes; its cycles then report why.
  std::chrono::milliseconds startup_timeout{5000};
  // Real time: the cycle period (1 s in flight; shorter in tests).
  std::uint64_t period_ns = platform::kFlightCyclePeriodNs;
  std::uint8_t track_id = 0;  // 0 .. can::kMaxTrackId
  // Fault drill (`acas stream --stop-intruder-after N`): only the first N cycles of each encounter
  // carry the intruder's track update; from t = N s on the cycle sends the ownship state (and
  // SYNC) alone, as a tracker that lost the intruder. The flight computer coasts the track, drops
  // it and says so in STATUS (DEGRADED, track dropped); the encounter is flown on with what it
  // advises. Empty: the track is sent every cycle.
  std::optional<std::uint32_t> stop_intruder_after;
  // After this many encounters in a row were abandoned the run stops (a flight computer in
  // FAULT would otherwise cost one timeout per encounter); 0: never.
  std::size_t max_abandoned_in_a_row = 3;
  // Keep every frame sent and received as candump -L lines, under this interface name.
  bool record = false;
  std::string record_interface = "vcan0";
  std::function<void(const CycleView&)> on_cycle;
};

// Frames received, by what became of them.
struct ReceiveCounts {
  std::uint64_t advisories = 0;  // accepted ADVISORY frames
  std::uint64_t qvalues = 0;
  std::uint64_t status_pages = 0;
  std::uint64_t unexpected_advisories = 0;  // valid, but for no cycle awaited (late, or extra)
  std::uint64_t error_frames = 0;
  std::uint64_t dropped = 0;  // refused by the transport (format, length, unsubscribed)
  // Decoding or counter failures, indexed by can::FrameCounter (only the kRejected* ones).
  std::array<std::uint64_t, can::kFrameCounterCount> rejected{};
};

struct StreamReport {
  StreamMode mode = StreamMode::kSync;
  bool closed_loop = false;
  std::optional<std::uint32_t> stop_intruder_after;  // the fault drill, if one was flown
  std::vector<EncounterOutcome> outcomes;  // one per encounter; meaningful where completed
  std::vector<bool> completed;             // flown to its end with every advisory received
  std::vector<ActionTrace> traces;         // the advisories received, per encounter
  std::vector<MissingAdvisory> missing;
  bool stopped = false;  // SIGINT / SIGTERM
  bool gave_up = false;  // max_abandoned_in_a_row reached
  std::uint64_t cycles = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t cycles_without_qvalues = 0;
  std::uint64_t timer_slips = 0;  // real time: periods the streamer itself missed
  ReceiveCounts received;
  std::optional<can::StatusReport> last_status;  // assembled from the pages received
  std::string record;                            // candump -L lines (options.record)

  std::size_t completed_count() const;
  // Every encounter flown to its end: the metrics are then exactly the evaluator's.
  bool complete() const { return completed_count() == completed.size(); }
};

// The receive filters of a streamer's transport: exactly the flight computer's outputs.
std::array<platform::CanFilter, can::kFlightOutputIds.size()> stream_filters();

// Plays `encounters` in order over `transport`, whose receive filters must pass the flight
// computer's outputs (stream_filters()). Throws std::runtime_error when an encounter's state
// cannot be put on the bus (a value beyond the DBC's ranges: the set, not the flight computer, is
// wrong) or the event loop fails; the flight computer's silence or faults are reported instead.
StreamReport stream_encounters(platform::FrameTransport& transport,
                               const std::vector<Encounter>& encounters,
                               const StreamOptions& options);

// Metrics over the completed encounters (all of them when report.complete()).
Metrics completed_metrics(const std::vector<Encounter>& encounters, const StreamReport& report);

// The report `acas stream --report` writes: mode, loop, per-encounter outcomes, metrics over the
// completed encounters, missing advisories with the flight computer's mode and reason, counters,
// the last status.
nlohmann::json to_json(const std::vector<Encounter>& encounters, const StreamReport& report);

}  // namespace acas::offline
