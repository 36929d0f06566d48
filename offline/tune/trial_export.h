// What `acas export --study S --trial T` takes from a study (schemas/tune.md, "Export"): one
// run's float network, checked against the SHA-256 the study recorded for it, with the task spec
// that trained and measured it, and the provenance the blob's manifest records.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "offline/model/float_mlp.h"
#include "offline/rl/train_config.h"
#include "offline/tune/study_store.h"

namespace acas::offline::tune {

struct TrialModel {
  TrialRecord trial;
  std::vector<RunRecord> runs;  // every seed of the trial
  RunRecord run;                // the chosen one
  bool counted = false;         // the chosen run is the seed the study scored the trial by
  nlohmann::json spec;          // its task.json: training config, evaluation set, calibration
  TrainConfig training;
  std::filesystem::path model_path;
  std::string model_sha256;
  FloatMlp model;
  std::uint8_t lookahead_s = 0;  // the horizon the run flew its blob with (run_lookahead_s)
};

// The trial's counted seed (its best, as the study scored it) or `seed_index`. Throws
// std::invalid_argument for a trial that does not exist, is not done, or a seed index that does
// not exist or did not finish; std::runtime_error where the model file or the evaluation set is
// not the one the study recorded (its SHA-256 differs).
TrialModel load_trial_model(const StudyStore& store, std::int64_t trial,
                            std::optional<int> seed_index);

// The horizon the trial's blob is sealed with: the one its run was evaluated with, so the blob
// certified is the network the study measured. `requested` is --lookahead (0: not given); another
// horizon throws std::invalid_argument.
std::uint8_t sealed_lookahead_s(const StudyStore& store, const TrialModel& m, unsigned requested);

// The manifest's provenance of the trial: the study file and its config hash, the trial and its
// reward parameters, every seed with its metrics and value, the chosen seed, the evaluation set.
nlohmann::json trial_provenance(const StudyStore& store, const TrialModel& m);

}  // namespace acas::offline::tune
