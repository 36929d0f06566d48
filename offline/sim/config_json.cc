#include "offline/sim/config_json.h"

namespace acas::offline {

namespace {

using nlohmann::json;

template <typename T>
void get(const json& j, const char* key, T& value) {
  if (j.contains(key)) {
    value = j.at(key).get<T>();
  }
}

void get(const json& j, const char* key, UniformRange& r) {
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
  get(j, "turn_rate_deg_s", d.turn_rate_deg_s);
  get(j, "climb_rate_ft_s", d.climb_rate_ft_s);
  get(j, "vertical_accel_ft_s2", d.vertical_accel_ft_s2);
  get(j, "response_delay_s", d.response_delay_s);
  get(j, "substeps", d.substeps);
  get(j, "min_speed_ft_s", d.min_speed_ft_s);
  get(j, "max_speed_ft_s", d.max_speed_ft_s);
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
  get(j, "duration_s", e.duration_s);
  get(j, "ownship_speed_ft_s", e.ownship_speed_ft_s);
  get(j, "intruder_speed_ft_s", e.intruder_speed_ft_s);
  get(j, "ownship_vz_ft_s", e.ownship_vz_ft_s);
  get(j, "intruder_vz_ft_s", e.intruder_vz_ft_s);
  get(j, "cpa_time_s", e.cpa_time_s);
  get(j, "hmd_max_ft", e.hmd_max_ft);
  get(j, "vmd_max_ft", e.vmd_max_ft);
  get(j, "min_initial_range_ft", e.min_initial_range_ft);
  get(j, "mean_maneuver_s", e.mean_maneuver_s);
  get(j, "mean_clear_s", e.mean_clear_s);
  get(j, "intruder_turn_rate_deg_s", e.intruder_turn_rate_deg_s);
  get(j, "intruder_climb_rate_ft_s", e.intruder_climb_rate_ft_s);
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
