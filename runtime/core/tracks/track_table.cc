#include "runtime/core/tracks/track_table.h"

#include <bit>

#include "runtime/core/tracks/frame_check.h"

namespace acas::tracks {

const char* to_string(TrackStatus status) {
  switch (status) {
    case TrackStatus::kOk:
      return "ok";
    case TrackStatus::kBadConfig:
      return "coast time over the limit";
  }
  return "unknown";
}

const char* to_string(TrackEvent event) {
  switch (event) {
    case TrackEvent::kPartStored:
      return "part stored";
    case TrackEvent::kUpdated:
      return "track updated";
    case TrackEvent::kRejected:
      return "rejected";
    case TrackEvent::kNotATrack:
      return "not a track frame";
  }
  return "unknown";
}

TrackStatus TrackTable::configure(const TrackConfig& config) {
  if (config.coast_cycles > kMaxCoastCycles) {
    return TrackStatus::kBadConfig;
  }
  *this = TrackTable{};
  config_ = config;
  return TrackStatus::kOk;
}

TrackEvent TrackTable::receive(const can::Frame& frame, FrameCounts& counts) {
  switch (can::classify(frame.id)) {
    case can::MessageKind::kIntruderHpos: {
      can::IntruderHposMsg m;
      if (!accept_frame(frame, m, checks_[kHpos], counts)) {
        return TrackEvent::kRejected;
      }
      heard_[kHpos] = true;
      return file_part(
          m.track_id, m.sequence, kHpos,
          [&m](obs::IntruderTrack& t) {
            t.rel_north = m.rel_north;
            t.rel_east = m.rel_east;
          },
          counts);
    }
    case can::MessageKind::kIntruderHvel: {
      can::IntruderHvelMsg m;
      if (!accept_frame(frame, m, checks_[kHvel], counts)) {
        return TrackEvent::kRejected;
      }
      heard_[kHvel] = true;
      return file_part(
          m.track_id, m.sequence, kHvel,
          [&m](obs::IntruderTrack& t) {
            t.vel_north = m.vel_north;
            t.vel_east = m.vel_east;
          },
          counts);
    }
    case can::MessageKind::kIntruderVert: {
      can::IntruderVertMsg m;
      if (!accept_frame(frame, m, checks_[kVert], counts)) {
        return TrackEvent::kRejected;
      }
      heard_[kVert] = true;
      return file_part(
          m.track_id, m.sequence, kVert,
          [&m](obs::IntruderTrack& t) {
            t.rel_up = m.rel_up;
            t.vel_up = m.vel_up;
          },
          counts);
    }
    default:
      return TrackEvent::kNotATrack;
  }
}

TrackTable::Slot* TrackTable::slot_for(std::uint8_t id, FrameCounts& counts) {
  Slot* free = nullptr;
  for (Slot& slot : slots_) {
    if (slot.used && slot.id == id) {
      return &slot;
    }
    if (!slot.used && free == nullptr) {
      free = &slot;
    }
  }
  if (free == nullptr) {
    counts.count(can::FrameCounter::kRejectedCapacity);
    refused_ += refused_ == UINT32_MAX ? 0U : 1U;
    return nullptr;
  }
  *free = Slot{};
  free->used = true;
  free->id = id;
  free->since_cycle = current_cycle_ + 1;
  return free;
}

template <typename Fill>
TrackEvent TrackTable::file_part(std::uint8_t id, std::uint8_t sequence, Part part, Fill fill,
                                 FrameCounts& counts) {
  Slot* slot = slot_for(id, counts);
  if (slot == nullptr) {
    return TrackEvent::kRejected;
  }
  const auto bit = static_cast<std::uint8_t>(1U << part);
  const bool collecting = slot->parts != 0;
  if (collecting && sequence == slot->sequence) {
    if ((slot->parts & bit) != 0) {  // this part of this update is in already
      counts.count(can::FrameCounter::kRejectedStale);
      return TrackEvent::kRejected;
    }
  } else if (slot->has_state && sequence == slot->state_sequence) {  // an update already used
    counts.count(can::FrameCounter::kRejectedStale);
    return TrackEvent::kRejected;
  } else {
    // A new update begins; the parts of one that never completed will not join anything.
    counts.count(can::FrameCounter::kRejectedStale,
                 static_cast<std::uint32_t>(std::popcount(slot->parts)));
    slot->sequence = sequence;
    slot->parts = 0;
  }
  fill(slot->pending);
  slot->parts = static_cast<std::uint8_t>(slot->parts | bit);
  if (slot->parts != kAllParts) {
    return TrackEvent::kPartStored;
  }
  slot->state = slot->pending;
  slot->has_state = true;
  slot->state_sequence = sequence;
  slot->since_cycle = current_cycle_ + 1;
  slot->parts = 0;
  return TrackEvent::kUpdated;
}

void TrackTable::free_slot(Slot& slot, FrameCounts& counts) {
  counts.count(can::FrameCounter::kRejectedStale,
               static_cast<std::uint32_t>(std::popcount(slot.parts)));
  slot = Slot{};
}

std::size_t TrackTable::begin_cycle(FrameCounts& counts) {
  ++current_cycle_;
  for (std::size_t p = 0; p < kPartCount; ++p) {
    if (!heard_[p]) {
      checks_[p].reset();
    }
    heard_[p] = false;
  }
  std::size_t dropped = 0;
  for (Slot& slot : slots_) {
    if (slot.used && age(slot) > config_.coast_cycles) {
      dropped += slot.has_state ? 1 : 0;
      free_slot(slot, counts);
    }
  }
  dropped_ += dropped_ == UINT32_MAX ? 0U : static_cast<std::uint32_t>(dropped);
  return dropped;
}

std::size_t TrackTable::usable(std::span<UsableTrack> out) const {
  std::size_t n = 0;
  for (const Slot& slot : slots_) {
    if (n == out.size()) {
      break;
    }
    if (!slot.used || !slot.has_state || age(slot) > config_.coast_cycles) {
      continue;
    }
    // Insertion by track id, so the batch order (and a tie between threats) does not depend on
    // the order in which tracks first appeared.
    std::size_t k = n;
    while (k > 0 && out[k - 1].id > slot.id) {
      out[k] = out[k - 1];
      --k;
    }
    out[k] = UsableTrack{slot.id, age(slot), slot.state};
    ++n;
  }
  return n;
}

void TrackTable::keep_fresh() {
  for (Slot& slot : slots_) {
    if (slot.used && slot.has_state && slot.since_cycle == current_cycle_ + 1) {
      slot.parts = 0;
    } else {
      slot = Slot{};
    }
  }
}

void TrackTable::reset_counter_checks() {
  for (can::CounterCheck& check : checks_) {
    check.reset();
  }
}

std::size_t TrackTable::slots_in_use() const {
  std::size_t n = 0;
  for (const Slot& slot : slots_) {
    n += slot.used ? 1 : 0;
  }
  return n;
}

}  // namespace acas::tracks
