// One run of a study: train one network with one trial's reward costs and one seed, fly it as
// int8 the way it would be exported, and write the raw metrics. The driver writes the run's
// task.json (everything the task needs, so it reads no study file: a Slurm node may not reach
// it); `acas tune task` runs it and writes result.json atomically beside it.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "offline/eval/evaluate.h"
#include "offline/export/exporter.h"
#include "offline/rl/train_config.h"
#include "offline/tune/executor.h"

namespace acas::offline::tune {

// <study>.runs: the study's directory (evaluation set, runs).
std::filesystem::path study_directory(const std::filesystem::path& study);
// <study>.runs/trial-0007/seed-2
std::filesystem::path run_directory(const std::filesystem::path& study, const TaskId& task);
inline std::filesystem::path task_spec_path(const std::filesystem::path& run_dir) {
  return run_dir / "task.json";
}
inline std::filesystem::path result_path(const std::filesystem::path& run_dir) {
  return run_dir / "result.json";
}

// The calibration a run quantizes its model with (task.json's "evaluation": in-flight
// observations on calibration_encounters uniform encounters of calibration_seed), and the run's
// evaluation set flown closed loop by `policy`. `acas export --study` uses both, so the blob it
// certifies is the network the study measured.
Calibration run_calibration(const FloatMlp& model, const TrainConfig& training,
                            const nlohmann::json& evaluation);
Metrics fly_run_evaluation(const PolicyFactory& policy, const nlohmann::json& evaluation,
                           unsigned threads);
// The look-ahead horizon the run's network is sealed and flown with (task.json's "evaluation";
// none in a task written before studies had one).
std::uint8_t run_lookahead_s(const nlohmann::json& evaluation);

// Trains (resuming from the run's checkpoint), evaluates, writes result.json: {"metrics": raw
// Metrics, "timings": {...}, "artifacts": {"model": {"path", "sha256"}, "encounters": {...}}}.
// Appends one line to task.log per invocation. Returns false when `stop` interrupted training
// (a checkpoint is written; running it again continues). Throws std::runtime_error.
bool run_task(const std::filesystem::path& run_dir, const std::atomic<bool>* stop);

}  // namespace acas::offline::tune
