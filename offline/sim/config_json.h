// JSON of the simulator's configs: the `dynamics` and `encounters` sections of a training config,
// and the copies an encounter file's metadata keeps. One mapping for every reader and writer.
#pragma once

#include <nlohmann/json.hpp>

#include "offline/sim/dynamics.h"
#include "offline/sim/encounter_file.h"
#include "offline/sim/uniform_generator.h"

namespace acas::offline {

// value = j[key] when j has the key; a missing key keeps the default already in value. The one
// way config sections are read, here and in offline/rl/train_config.cc.
template <typename T>
void read_if_present(const nlohmann::json& j, const char* key, T& value) {
  if (j.contains(key)) {
    value = j.at(key).get<T>();
  }
}

// Keys absent from `j` keep their value in `base`. Types are the schema's to check
// (schemas/train.schema.json); a wrong type here throws nlohmann::json::exception.
DynamicsConfig dynamics_from_json(const nlohmann::json& j, const DynamicsConfig& base = {});
nlohmann::json to_json(const DynamicsConfig& config);

UniformEncounterConfig uniform_config_from_json(const nlohmann::json& j,
                                                const UniformEncounterConfig& base = {});
nlohmann::json to_json(const UniformEncounterConfig& config);

// The dynamics a set was generated with (they decide its nominal-NMAC labels): its metadata's
// "dynamics", the defaults where absent.
DynamicsConfig generation_dynamics(const EncounterSet& set);

}  // namespace acas::offline
