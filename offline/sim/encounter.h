// One encounter as the simulator replays it: both aircraft's initial states and, for each, the
// commands it flies on its own (the intruder always; the ownship while its advisory is
// clear of conflict). schemas/encounters.md defines the file that holds a set of them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "offline/sim/dynamics.h"

namespace acas::offline {

// A command that holds from start_s until the next segment starts (or the encounter ends).
struct CommandSegment {
  std::uint32_t start_s = 0;
  float turn_rate_deg_s = 0.0F;
  float target_vz_ft_s = 0.0F;
  float accel_ft_s2 = 0.0F;
};

struct Encounter {
  std::uint64_t id = 0;  // the generator's candidate counter: (seed, id) redraws it
  std::uint32_t duration_s = 0;
  bool nominal_nmac = false;  // an NMAC happens if the ownship never alerts
  // Likelihood weight of this encounter relative to its generator's own distribution (1 for an
  // unstratified set), so stratified metrics can be re-weighted.
  double weight = 1.0;
  AircraftState ownship;
  AircraftState intruder;
  std::vector<CommandSegment> ownship_commands;  // sorted by start_s, the first at 0
  std::vector<CommandSegment> intruder_commands;
};

// The command in force at time t (whole seconds) of a segment list.
Command command_at(const std::vector<CommandSegment>& segments, std::uint32_t t);

// Throws std::invalid_argument naming the field: no segments, a first segment not at 0, starts
// not strictly increasing or not before duration_s, non-finite values, zero duration.
void validate_encounter(const Encounter& encounter);

}  // namespace acas::offline
