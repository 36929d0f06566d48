// Everything `acas train` is configured by (schemas/train.schema.json validates the file; the
// defaults are the members' initialisers here, and the resolved config is written beside the
// run so that it can be repeated exactly).
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "offline/rl/q_learner.h"
#include "offline/rl/reward.h"
#include "offline/sim/dynamics.h"
#include "offline/sim/uniform_generator.h"

namespace acas::offline {

// Where the episodes come from (training_encounters.h).
enum class EncounterSourceKind : std::uint8_t { kUniform, kLlcem, kMix };
struct TrainingSource {
  EncounterSourceKind kind = EncounterSourceKind::kUniform;
  // LLCEM: the share of episodes drawn from the model's NMAC cell, in [0, 0.95] (0: the model as
  // it is, about 0.3 % NMACs).
  double nmac_rate = 0.5;
  double llcem_share = 0.5;  // mix: the share of episodes from LLCEM, the rest uniform
};

struct TrainEvaluationConfig {
  std::uint64_t every_steps = 50'000;  // 0: only at the end
  std::size_t encounters = 2000;       // a natural (unstratified) uniform set
  std::uint64_t seed = 7'000'001;      // never the training seed: held out
};

struct TrainConfig {
  std::uint64_t seed = 1;
  std::uint64_t total_steps = 400'000;  // environment steps (one decision of one encounter)
  std::size_t environments = 32;        // encounters flown in lockstep
  unsigned threads = 0;                 // 0: all hardware threads
  std::vector<std::uint16_t> hidden = {64, 64, 64};
  LearnerConfig learner;
  std::size_t batch_size = 256;
  std::size_t replay_capacity = 200'000;
  std::uint64_t warmup_steps = 5'000;  // transitions collected before the first update
  double transitions_per_update = 4.0;
  double epsilon_start = 1.0;
  double epsilon_end = 0.05;
  std::uint64_t epsilon_decay_steps = 150'000;
  RewardConfig reward;
  UniformEncounterConfig encounters;  // the uniform generator's settings
  TrainingSource source;
  DynamicsConfig dynamics;
  std::uint64_t log_every_steps = 10'000;
  std::uint64_t checkpoint_every_steps = 50'000;
  TrainEvaluationConfig evaluation;
};

// The JSON Schema of the config file (schemas/train.schema.json, compiled in).
const nlohmann::json& train_config_schema();

// Validates `document` against the schema (unknown keys, types, ranges: one message naming
// `source` and the JSON pointer) and the cross-field rules, then fills the defaults.
TrainConfig train_config_from_json(const nlohmann::json& document, const std::string& source);
nlohmann::json to_json(const TrainConfig& config);

// SHA-256 (hex) of the resolved config's canonical JSON: what a checkpoint and a blob manifest
// record, so a resume with another config is refused.
std::string config_hash(const TrainConfig& config);

}  // namespace acas::offline
