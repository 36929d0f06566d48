// Everything a reward-tuning study is configured by (schemas/tune.schema.json validates the file;
// defaults are the members' initialisers here). The study file keeps the resolved config, with the
// base training config inlined, so a study resumes and its tasks run without the original files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "offline/eval/evaluate.h"
#include "offline/optimize/proposer.h"
#include "offline/optimize/search_space.h"
#include "offline/rl/train_config.h"
#include "offline/tune/gates.h"

namespace acas::offline::tune {

struct StudyEvaluation {
  // An encounter file, or (empty) a set generated once into the study's directory, from the
  // paper's uniform generator or, as the paper tuned, from LLCEM (bundled model, likelihood
  // weighting): "uniform" or "llcem".
  std::string encounters;
  std::string source = "uniform";
  std::size_t count = 2000;
  double nominal_nmac_fraction = 0.5;
  std::uint64_t seed = 7;
  std::size_t calibration_encounters = 400;  // drawn with seed + 1, as `acas train --export-key`
  // The horizon every run's blob is sealed and flown with (runtime/core/lookahead), s; 0: none.
  // A study measures the network as it will fly, so `acas export --study` seals this one too.
  std::uint8_t lookahead_s = 0;
};

enum class ExecutorKind { kLocal, kSlurm };

struct SlurmOptions {
  std::string partition;  // empty: the cluster's default
  std::string time_limit = "04:00:00";
  std::string memory;
  std::vector<std::string> extra_args;
  double poll_seconds = 10.0;
};

struct ExecutorConfig {
  ExecutorKind kind = ExecutorKind::kLocal;
  int max_attempts = 3;
  unsigned threads_per_task = 1;
  unsigned processes = 2;  // local: tasks at once
  SlurmOptions slurm;
};

struct StudyConfig {
  std::uint64_t seed = 1;
  TrainConfig training;         // the base: reward costs and seed are set per run
  optimize::SearchSpace space;  // default: reward_search_space()
  std::size_t initial_design = 10;
  std::size_t trials = 50;
  std::size_t concurrency = 2;
  std::size_t seeds_per_trial = 3;
  StudyEvaluation evaluation;
  ScoreConfig score;
  double max_alert_variance = 1e-3;
  optimize::ProposerOptions proposer;
  // `proposer.constraints: "gates"`: the proposer takes the evaluation gates as constraints
  // (schemas/tune.md, "Proposals"), so expected improvement is not spent where the winner could
  // not be certified.
  bool gate_constraints = false;
  ExecutorConfig executor;
  ExportGates gates;  // what `acas export --study` certifies
};

const nlohmann::json& study_config_schema();

// Validates `document` (schema, then the rules it cannot express: lower < upper, a parameter
// named twice, initial_design <= trials), resolves the training config (a path relative to
// `base_dir`) and the encounter file's path. Throws ConfigError naming `source` and the pointer.
StudyConfig study_config_from_json(const nlohmann::json& document, const std::string& source,
                                   const std::filesystem::path& base_dir);
// The resolved config: training inline, every default written; study_config_from_json reads it
// back to the same config.
nlohmann::json to_json(const StudyConfig& config);

// The training config of one run: the base with these reward costs (in the space's order) and
// the seed of seed index k.
TrainConfig run_training_config(const StudyConfig& config, const Eigen::VectorXd& parameters,
                                std::size_t seed_index);

}  // namespace acas::offline::tune
