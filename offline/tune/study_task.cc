#include "offline/tune/study_task.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "offline/common/atomic_file.h"
#include "offline/common/digest.h"
#include "offline/eval/evaluate.h"
#include "offline/export/exporter.h"
#include "offline/model/float_model_file.h"
#include "offline/quantize/quantize.h"
#include "offline/rl/trainer.h"
#include "offline/sim/config_json.h"
#include "offline/sim/encounter_file.h"
#include "offline/sim/uniform_generator.h"
#include "offline/tune/study_store.h"
#include "runtime/core/mlp/dispatch.h"

namespace acas::offline::tune {

namespace {

using nlohmann::json;
using Seconds = std::chrono::duration<double>;

std::string file_sha256_hex(const std::filesystem::path& path) {
  return sha256_hex(read_file(path));
}

const mlp::KernelOps& kernel_from_environment() {
  const mlp::KernelRequest request = mlp::kernel_request(nullptr);
  const mlp::KernelOps* ops = nullptr;
  const mlp::DispatchStatus status =
      mlp::select_kernel(request.name, mlp::detect_cpu_features(), &ops);
  if (status != mlp::DispatchStatus::kOk) {
    throw std::runtime_error(std::string(request.source) + " " + request.name + ": " +
                             mlp::to_string(status));
  }
  return *ops;
}

// The float model through the export recipe (offline/export: prepare_export, default settings,
// calibrated on the observations it meets in flight on encounters of their own seed, as `acas
// export --study` calibrates it), then flown through the runtime's engine with the study's
// look-ahead: the metrics are those of what would ship.
Metrics evaluate_as_exported(const FloatMlp& model, const TrainConfig& training,
                             const json& evaluation) {
  const mlp::KernelOps& kernel = kernel_from_environment();
  ExportSettings settings;
  settings.kernel = &kernel;
  settings.lookahead_s = run_lookahead_s(evaluation);
  const PreparedExport prepared =
      prepare_export(model, run_calibration(model, training, evaluation), settings);
  return fly_run_evaluation(int8_policy(prepared.quantized, kernel, settings.lookahead_s),
                            evaluation, training.threads);
}

void log_invocation(const std::filesystem::path& run_dir) {
  std::ofstream log(run_dir / "task.log", std::ios::app);
  log << utc_now() << " start pid " << ::getpid() << "\n";
}

}  // namespace

Calibration run_calibration(const FloatMlp& model, const TrainConfig& training,
                            const json& evaluation) {
  const std::size_t calibration_count = evaluation.at("calibration_encounters").get<std::size_t>();
  const std::uint64_t calibration_seed = evaluation.at("calibration_seed").get<std::uint64_t>();
  const std::vector<Encounter> calibration_set =
      generate_uniform_set(training.encounters, training.dynamics, calibration_count, std::nullopt,
                           calibration_seed, training.threads)
          .encounters;
  return in_flight_calibration(model, calibration_set, calibration_count / 2, training.dynamics,
                               "uniform generator, seed " + std::to_string(calibration_seed));
}

Metrics fly_run_evaluation(const PolicyFactory& policy, const json& evaluation, unsigned threads) {
  const EncounterSet set = load_encounter_set(evaluation.at("encounters").get<std::string>());
  FlyOptions fly;
  fly.dynamics = generation_dynamics(set);
  fly.threads = threads;
  return summarize(set.encounters, fly_encounters(set.encounters, policy, fly));
}

std::uint8_t run_lookahead_s(const json& evaluation) {
  return evaluation.value("lookahead_s", std::uint8_t{0});
}

std::filesystem::path study_directory(const std::filesystem::path& study) {
  return std::filesystem::absolute(study).string() + ".runs";
}

std::filesystem::path run_directory(const std::filesystem::path& study, const TaskId& task) {
  char trial[32];
  std::snprintf(trial, sizeof trial, "trial-%04lld", static_cast<long long>(task.trial));
  return study_directory(study) / trial / ("seed-" + std::to_string(task.seed_index));
}

bool run_task(const std::filesystem::path& run_dir, const std::atomic<bool>* stop) {
  const std::vector<std::uint8_t> bytes = read_file(task_spec_path(run_dir));
  const json spec = json::parse(bytes.begin(), bytes.end());
  log_invocation(run_dir);
  const TrainConfig training = train_config_from_json(spec.at("training"), "task.json /training");

  const auto train_start = std::chrono::steady_clock::now();
  Trainer trainer(training, run_dir / "train");
  const std::uint64_t resumed_at = trainer.steps();
  if (!trainer.run([](const TrainStatus&) {}, stop)) {
    return false;
  }
  const double train_s = Seconds(std::chrono::steady_clock::now() - train_start).count();

  const auto eval_start = std::chrono::steady_clock::now();
  const Metrics metrics = evaluate_as_exported(trainer.model(), training, spec.at("evaluation"));
  const double eval_s = Seconds(std::chrono::steady_clock::now() - eval_start).count();

  const std::filesystem::path model = run_dir / "train" / "model.fmlp";
  const std::string encounters = spec.at("evaluation").at("encounters").get<std::string>();
  const json result = {
      {"trial", spec.at("trial")},
      {"seed_index", spec.at("seed_index")},
      {"seed", training.seed},
      {"metrics", to_json(metrics)},
      {"timings", {{"train_s", train_s}, {"eval_s", eval_s}, {"resumed_at_step", resumed_at}}},
      {"artifacts",
       {{"model", {{"path", model.string()}, {"sha256", file_sha256_hex(model)}}},
        {"encounters", {{"path", encounters}, {"sha256", file_sha256_hex(encounters)}}}}},
      {"config_hash", config_hash(training)},
      {"finished_utc", utc_now()}};
  write_file_atomically(result_path(run_dir), result.dump(2) + "\n");
  return true;
}

}  // namespace acas::offline::tune
