#include "offline/sim/encounter.h"

#include <cmath>
#include <stdexcept>

namespace acas::offline {

namespace {

void check_finite(double value, const char* field) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(std::string(field) + " is not finite");
  }
}

void check_state(const AircraftState& s, const std::string& who) {
  check_finite(s.north_ft, (who + " north_ft").c_str());
  check_finite(s.east_ft, (who + " east_ft").c_str());
  check_finite(s.up_ft, (who + " up_ft").c_str());
  check_finite(s.speed_ft_s, (who + " speed_ft_s").c_str());
  check_finite(s.track_rad, (who + " track_rad").c_str());
  check_finite(s.vz_ft_s, (who + " vz_ft_s").c_str());
  if (s.speed_ft_s < 0.0) {
    throw std::invalid_argument(who + " speed_ft_s is negative");
  }
}

void check_segments(const std::vector<CommandSegment>& segments, std::uint32_t duration,
                    const std::string& who) {
  if (segments.empty() || segments.front().start_s != 0) {
    throw std::invalid_argument(who + " commands must start with a segment at t = 0");
  }
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const CommandSegment& s = segments[i];
    if (i > 0 && s.start_s <= segments[i - 1].start_s) {
      throw std::invalid_argument(who + " command " + std::to_string(i) +
                                  " does not start after the previous one");
    }
    if (s.start_s >= duration) {
      throw std::invalid_argument(who + " command " + std::to_string(i) +
                                  " starts at or after the end of the encounter");
    }
    check_finite(s.turn_rate_deg_s, (who + " turn_rate_deg_s").c_str());
    check_finite(s.target_vz_ft_s, (who + " target_vz_ft_s").c_str());
    check_finite(s.accel_ft_s2, (who + " accel_ft_s2").c_str());
  }
}

}  // namespace

Command command_at(const std::vector<CommandSegment>& segments, std::uint32_t t) {
  const CommandSegment* current = &segments.front();
  for (const CommandSegment& s : segments) {
    if (s.start_s > t) {
      break;
    }
    current = &s;
  }
  return {current->turn_rate_deg_s, current->target_vz_ft_s, current->accel_ft_s2};
}

void validate_encounter(const Encounter& encounter) {
  if (encounter.duration_s == 0) {
    throw std::invalid_argument("duration_s is 0");
  }
  if (!std::isfinite(encounter.weight) || encounter.weight < 0.0) {
    throw std::invalid_argument("weight is negative or not finite");
  }
  check_state(encounter.ownship, "ownship");
  check_state(encounter.intruder, "intruder");
  check_segments(encounter.ownship_commands, encounter.duration_s, "ownship");
  check_segments(encounter.intruder_commands, encounter.duration_s, "intruder");
}

}  // namespace acas::offline
