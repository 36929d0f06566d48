// The flight computer's intruder tracks: a fixed table of config::kMaxIntruders slots keyed by
// track id, fed the INTRUDER_HPOS / HVEL / VERT frames of schemas/acas.dbc. It joins the three
// parts of one update by (track id, sequence), checks every frame (frame_check.h) and counts what
// it refuses, coasts a track that stops updating on its last state and then drops it. README.md
// here states the rules; schemas/can.md ("Track table") is the contract.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "runtime/core/can/counter_check.h"
#include "runtime/core/can/frame.h"
#include "runtime/core/config/capacities.h"
#include "runtime/core/obs/observation.h"
#include "runtime/core/tracks/frame_counts.h"

namespace acas::tracks {

// Cycles a track may coast on its last state: long enough for a tracker's hiccup, short enough
// that a track is never flown on a position a minute old.
inline constexpr std::uint32_t kMaxCoastCycles = 30;

struct TrackConfig {
  // Cycles a track is still used after the cycle of its last complete update; it is dropped at
  // the start of the cycle after that. 0: a track is used only in the cycle after its update.
  std::uint32_t coast_cycles = 3;
};

enum class TrackStatus : std::uint8_t { kOk, kBadConfig };
const char* to_string(TrackStatus status);

// What one received frame did.
enum class TrackEvent : std::uint8_t {
  kPartStored,  // joined its track's current update, which still misses a part
  kUpdated,     // completed the update: the track holds a new state
  kRejected,    // refused and counted under its can::FrameCounter
  kNotATrack,   // no INTRUDER_* identifier: not this table's frame, nothing counted
};
const char* to_string(TrackEvent event);

// A track as a cycle uses it.
struct UsableTrack {
  std::uint8_t id = 0;
  std::uint32_t age_cycles = 0;  // 0: updated since the previous cycle; 1..coast: coasting
  obs::IntruderTrack state;
};

class TrackTable {
 public:
  // Empties the table and takes the configuration (kBadConfig: coast_cycles > kMaxCoastCycles,
  // and the table keeps its previous configuration).
  TrackStatus configure(const TrackConfig& config);

  // One received frame: counted in `counts` when refused (codec, counter, stale, capacity).
  TrackEvent receive(const can::Frame& frame, FrameCounts& counts);

  // Starts the next cycle: tracks whose last update is more than coast_cycles cycles old are
  // dropped (returned, and added to dropped()), slots that never completed an update within that
  // time are freed (their parts counted as stale), and the counter check of an INTRUDER_* message
  // that was silent for the whole previous cycle starts over (its sender may have restarted).
  std::size_t begin_cycle(FrameCounts& counts);

  // The tracks the cycle begun last uses, ordered by track id; returns how many were written.
  std::size_t usable(std::span<UsableTrack> out) const;

  // Sync mode Reset: keeps only the tracks updated since the previous cycle (the new scenario's
  // first update) and forgets everything else, without counting it as dropped.
  void keep_fresh();
  // The link came back: the INTRUDER_* counter checks start over.
  void reset_counter_checks();

  std::size_t slots_in_use() const;
  std::uint32_t dropped() const { return dropped_; }
  // New tracks refused because the table was full (also counted as kRejectedCapacity frames).
  std::uint32_t refused() const { return refused_; }

 private:
  enum Part : std::uint8_t { kHpos, kHvel, kVert, kPartCount };
  static constexpr std::uint8_t kAllParts = (1U << kPartCount) - 1U;

  struct Slot {
    bool used = false;
    std::uint8_t id = 0;
    // The update being collected: its sequence and the parts in so far.
    std::uint8_t sequence = 0;
    std::uint8_t parts = 0;
    obs::IntruderTrack pending;
    // The last complete update, and the cycle it is first used in (for a slot that never
    // completed one, the cycle after it was opened).
    bool has_state = false;
    std::uint8_t state_sequence = 0;
    obs::IntruderTrack state;
    std::uint32_t since_cycle = 0;
  };

  // The slot of `id`, a newly opened one, or null when the table is full (counted).
  Slot* slot_for(std::uint8_t id, FrameCounts& counts);
  // Files one part of update `sequence` of track `id`; `fill` writes the part's fields.
  template <typename Fill>
  TrackEvent file_part(std::uint8_t id, std::uint8_t sequence, Part part, Fill fill,
                       FrameCounts& counts);
  std::uint32_t age(const Slot& slot) const { return current_cycle_ - slot.since_cycle; }
  void free_slot(Slot& slot, FrameCounts& counts);

  TrackConfig config_;
  std::array<Slot, config::kMaxIntruders> slots_{};
  std::array<can::CounterCheck, kPartCount> checks_{};
  std::array<bool, kPartCount> heard_{};  // a frame of that message since the last cycle began
  std::uint32_t current_cycle_ = 0;       // the cycle begun last
  std::uint32_t dropped_ = 0;
  std::uint32_t refused_ = 0;
};

}  // namespace acas::tracks
