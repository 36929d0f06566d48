#include "offline/rl/train_config.h"

#include <stdexcept>

#include "offline/common/digest.h"
#include "offline/json_schema/json_schema.h"
#include "offline/rl/train_schema.h"
#include "offline/sim/config_json.h"

namespace acas::offline {

namespace {

using nlohmann::json;

const json& section(const json& j, const char* key) {
  static const json empty = json::object();
  return j.contains(key) ? j.at(key) : empty;
}

}  // namespace

const json& train_config_schema() {
  static const json schema = json::parse(kTrainSchemaJson);
  return schema;
}

TrainConfig train_config_from_json(const json& document, const std::string& source) {
  validate_json(document, train_config_schema(), source);
  TrainConfig c;
  read_if_present(document, "seed", c.seed);
  read_if_present(document, "total_steps", c.total_steps);
  read_if_present(document, "environments", c.environments);
  read_if_present(document, "threads", c.threads);
  read_if_present(section(document, "network"), "hidden", c.hidden);

  const json& dqn = section(document, "dqn");
  read_if_present(dqn, "gamma", c.learner.gamma);
  read_if_present(dqn, "learning_rate", c.learner.learning_rate);
  read_if_present(dqn, "batch_size", c.batch_size);
  read_if_present(dqn, "replay_capacity", c.replay_capacity);
  read_if_present(dqn, "warmup_steps", c.warmup_steps);
  read_if_present(dqn, "transitions_per_update", c.transitions_per_update);
  if (dqn.contains("loss")) {
    c.learner.loss = dqn.at("loss") == "mse" ? Loss::kMse : Loss::kHuber;
  }
  read_if_present(dqn, "huber_delta", c.learner.huber_delta);
  if (dqn.contains("precision")) {
    c.learner.precision = dqn.at("precision") == "bf16" ? Precision::kBf16 : Precision::kFp32;
  }
  read_if_present(dqn, "grad_clip_norm", c.learner.grad_clip_norm);
  const json& adam = section(dqn, "adam");
  read_if_present(adam, "beta1", c.learner.adam_beta1);
  read_if_present(adam, "beta2", c.learner.adam_beta2);
  read_if_present(adam, "epsilon", c.learner.adam_epsilon);
  const json& target = section(dqn, "target");
  if (target.contains("mode")) {
    c.learner.target_update =
        target.at("mode") == "polyak" ? TargetUpdate::kPolyak : TargetUpdate::kPeriod;
  }
  read_if_present(target, "period", c.learner.target_period);
  read_if_present(target, "tau", c.learner.polyak_tau);

  const json& exploration = section(document, "exploration");
  read_if_present(exploration, "epsilon_start", c.epsilon_start);
  read_if_present(exploration, "epsilon_end", c.epsilon_end);
  read_if_present(exploration, "decay_steps", c.epsilon_decay_steps);

  const json& reward = section(document, "reward");
  read_if_present(reward, "alert", c.reward.alert);
  read_if_present(reward, "reversal", c.reward.reversal);
  read_if_present(reward, "cease_alert", c.reward.cease_alert);
  read_if_present(reward, "combined_opening", c.reward.combined_opening);

  c.encounters = uniform_config_from_json(section(document, "encounters"));
  const json& episodes = section(document, "encounter_source");
  std::string kind = "uniform";
  read_if_present(episodes, "kind", kind);
  c.source.kind = kind == "llcem" ? EncounterSourceKind::kLlcem
                  : kind == "mix" ? EncounterSourceKind::kMix
                                  : EncounterSourceKind::kUniform;
  read_if_present(episodes, "nmac_rate", c.source.nmac_rate);
  read_if_present(episodes, "llcem_share", c.source.llcem_share);
  c.dynamics = dynamics_from_json(section(document, "dynamics"));
  const DynamicsConfig& d = c.dynamics;

  const json& logging = section(document, "logging");
  read_if_present(logging, "log_every_steps", c.log_every_steps);
  read_if_present(logging, "checkpoint_every_steps", c.checkpoint_every_steps);
  const json& evaluation = section(document, "evaluation");
  read_if_present(evaluation, "every_steps", c.evaluation.every_steps);
  read_if_present(evaluation, "encounters", c.evaluation.encounters);
  read_if_present(evaluation, "seed", c.evaluation.seed);

  // Rules the schema cannot express, reported the same way.
  auto fail = [&](const std::string& pointer, const std::string& what) {
    throw ConfigError(source + ": " + pointer + ": " + what);
  };
  try {
    validate(c.encounters);
  } catch (const std::invalid_argument& error) {
    fail("/encounters", error.what());
  }
  if (d.min_speed_ft_s > d.max_speed_ft_s) {
    fail("/dynamics", "min_speed_ft_s is above max_speed_ft_s");
  }
  if (c.epsilon_end > c.epsilon_start) {
    fail("/exploration", "epsilon_end is above epsilon_start; exploration only decays");
  }
  if (c.batch_size > c.replay_capacity) {
    fail("/dqn/batch_size", "is larger than replay_capacity");
  }
  return c;
}

json to_json(const TrainConfig& c) {
  const LearnerConfig& l = c.learner;
  json reward = {{"alert", c.reward.alert},
                 {"reversal", c.reward.reversal},
                 {"cease_alert", c.reward.cease_alert}};
  // Written only when charged, so that every config from before the term keeps its canonical form
  // and hash (the studies, checkpoints and manifests that record them).
  if (c.reward.combined_opening != 0.0) {
    reward["combined_opening"] = c.reward.combined_opening;
  }
  return {
      {"seed", c.seed},
      {"total_steps", c.total_steps},
      {"environments", c.environments},
      {"threads", c.threads},
      {"network", {{"hidden", c.hidden}}},
      {"dqn",
       {{"gamma", l.gamma},
        {"learning_rate", l.learning_rate},
        {"batch_size", c.batch_size},
        {"replay_capacity", c.replay_capacity},
        {"warmup_steps", c.warmup_steps},
        {"transitions_per_update", c.transitions_per_update},
        {"loss", l.loss == Loss::kMse ? "mse" : "huber"},
        {"huber_delta", l.huber_delta},
        {"grad_clip_norm", l.grad_clip_norm},
        {"precision", l.precision == Precision::kBf16 ? "bf16" : "fp32"},
        {"adam", {{"beta1", l.adam_beta1}, {"beta2", l.adam_beta2}, {"epsilon", l.adam_epsilon}}},
        {"target",
         {{"mode", l.target_update == TargetUpdate::kPolyak ? "polyak" : "period"},
          {"period", l.target_period},
          {"tau", l.polyak_tau}}}}},
      {"exploration",
       {{"epsilon_start", c.epsilon_start},
        {"epsilon_end", c.epsilon_end},
        {"decay_steps", c.epsilon_decay_steps}}},
      {"reward", reward},
      {"encounters", to_json(c.encounters)},
      {"encounter_source",
       {{"kind", c.source.kind == EncounterSourceKind::kLlcem ? "llcem"
                 : c.source.kind == EncounterSourceKind::kMix ? "mix"
                                                              : "uniform"},
        {"nmac_rate", c.source.nmac_rate},
        {"llcem_share", c.source.llcem_share}}},
      {"dynamics", to_json(c.dynamics)},
      {"logging",
       {{"log_every_steps", c.log_every_steps},
        {"checkpoint_every_steps", c.checkpoint_every_steps}}},
      {"evaluation",
       {{"every_steps", c.evaluation.every_steps},
        {"encounters", c.evaluation.encounters},
        {"seed", c.evaluation.seed}}}};
}

std::string config_hash(const TrainConfig& config) {
  return sha256_hex(to_json(config).dump());
}

}  // namespace acas::offline
