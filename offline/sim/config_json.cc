#include "offline/sim/config_json.h"

namespace acas::offline {

namespace {

using nlohmann::json;

void read_if_present(const json& j, const char* key, UniformRange& r) {
  if (j.contains(key)) {
    r.lo = j.at(key).at(0).get<double>();
    r.hi = j.at(key).at(1).get<double>();
  }
}

json range(const UniformRange& r) {
  return json::array({r.lo, r.hi});
}

}  // namespace

DynamicsConfig dynamics_from_json(const json& j, const DynamicsConfig& base) {
  DynamicsConfig d = base;
  read_if_present(j, "turn_rate_deg_s", d.turn_rate_deg_s);
  read_if_present(j, "climb_rate_ft_s", d.climb_rate_ft_s);
  read_if_present(j, "vertical_accel_ft_s2", d.vertical_accel_ft_s2);
  read_if_present(j, "response_delay_s", d.response_delay_s);
  read_if_present(j, "substeps", d.substeps);
  read_if_present(j, "min_speed_ft_s", d.min_speed_ft_s);
  read_if_present(j, "max_speed_ft_s", d.max_speed_ft_s);
  return d;
}

json to_json(const DynamicsConfig& d) {
  return {{"turn_rate_deg_s", d.turn_rate_deg_s},
          {"climb_rate_ft_s", d.climb_rate_ft_s},
          {"vertical_accel_ft_s2", d.vertical_accel_ft_s2},
          {"response_delay_s", d.response_delay_s},
          {"substeps", d.substeps},
          {"min_speed_ft_s", d.min_speed_ft_s},
          {"max_speed_ft_s", d.max_speed_ft_s}};
}

UniformEncounterConfig uniform_config_from_json(const json& j, const UniformEncounterConfig& base) {
  UniformEncounterConfig e = base;
  read_if_present(j, "duration_s", e.duration_s);
  read_if_present(j, "ownship_speed_ft_s", e.ownship_speed_ft_s);
  read_if_present(j, "intruder_speed_ft_s", e.intruder_speed_ft_s);
  read_if_present(j, "ownship_vz_ft_s", e.ownship_vz_ft_s);
  read_if_present(j, "intruder_vz_ft_s", e.intruder_vz_ft_s);
  read_if_present(j, "cpa_time_s", e.cpa_time_s);
  read_if_present(j, "hmd_max_ft", e.hmd_max_ft);
  read_if_present(j, "vmd_max_ft", e.vmd_max_ft);
  read_if_present(j, "min_initial_range_ft", e.min_initial_range_ft);
  read_if_present(j, "mean_maneuver_s", e.mean_maneuver_s);
  read_if_present(j, "mean_clear_s", e.mean_clear_s);
  read_if_present(j, "intruder_turn_rate_deg_s", e.intruder_turn_rate_deg_s);
  read_if_present(j, "intruder_climb_rate_ft_s", e.intruder_climb_rate_ft_s);
  return e;
}

json to_json(const UniformEncounterConfig& e) {
  return {{"duration_s", e.duration_s},
          {"ownship_speed_ft_s", range(e.ownship_speed_ft_s)},
          {"intruder_speed_ft_s", range(e.intruder_speed_ft_s)},
          {"ownship_vz_ft_s", range(e.ownship_vz_ft_s)},
          {"intruder_vz_ft_s", range(e.intruder_vz_ft_s)},
          {"cpa_time_s", range(e.cpa_time_s)},
          {"hmd_max_ft", e.hmd_max_ft},
          {"vmd_max_ft", e.vmd_max_ft},
          {"min_initial_range_ft", e.min_initial_range_ft},
          {"mean_maneuver_s", e.mean_maneuver_s},
          {"mean_clear_s", e.mean_clear_s},
          {"intruder_turn_rate_deg_s", e.intruder_turn_rate_deg_s},
          {"intruder_climb_rate_ft_s", e.intruder_climb_rate_ft_s}};
}

DynamicsConfig generation_dynamics(const EncounterSet& set) {
  return set.metadata.contains("dynamics") ? dynamics_from_json(set.metadata["dynamics"])
                                           : DynamicsConfig{};
}

}  // namespace acas::offline
