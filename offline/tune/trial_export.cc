#include "offline/tune/trial_export.h"

#include <stdexcept>

#include "offline/common/atomic_file.h"
#include "offline/common/digest.h"
#include "offline/common/provenance_path.h"
#include "offline/model/float_model_file.h"
#include "offline/tune/study.h"
#include "offline/tune/study_task.h"

namespace acas::offline::tune {

namespace {

using nlohmann::json;

std::string trial_name(const StudyStore& store, std::int64_t trial) {
  return store.path().string() + ": trial " + std::to_string(trial);
}

const RunRecord& chosen_run(const StudyStore& store, const TrialModel& m,
                            std::optional<int> seed_index) {
  const int k = seed_index.value_or(m.trial.best_seed);
  for (const RunRecord& r : m.runs) {
    if (r.seed_index != k) {
      continue;
    }
    if (r.status != RunStatus::kDone) {
      throw std::invalid_argument(trial_name(store, m.trial.id) + " seed " + std::to_string(k) +
                                  " is " + to_string(r.status) + ", not done; export a done seed");
    }
    return r;
  }
  throw std::invalid_argument(trial_name(store, m.trial.id) + " has no seed index " +
                              std::to_string(k) + " (it has 0 to " +
                              std::to_string(m.runs.size() - 1) + ")");
}

// The recorded SHA-256 of a run's artifact against the file as it is now.
void check_artifact(const json& artifact, const std::filesystem::path& path,
                    const std::string& what) {
  const std::string recorded = artifact.at("sha256").get<std::string>();
  const std::string now = sha256_hex(read_file(path));
  if (now != recorded) {
    throw std::runtime_error(path.string() + ": SHA-256 " + now + " is not the " + recorded +
                             " the study recorded for the " + what +
                             "; it was changed after the run, so the study's metrics are not its "
                             "metrics: export another seed or rerun the trial");
  }
}

json parameters_json(const StudyConfig& config, const TrialRecord& t) {
  json j = json::object();
  for (Eigen::Index i = 0; i < config.space.dimension(); ++i) {
    j[config.space.names[static_cast<std::size_t>(i)]] = t.parameters(i);
  }
  return j;
}

}  // namespace

TrialModel load_trial_model(const StudyStore& store, std::int64_t trial,
                            std::optional<int> seed_index) {
  TrialModel m;
  m.trial = store.trial(trial);
  if (m.trial.status != RunStatus::kDone) {
    throw std::invalid_argument(trial_name(store, trial) + " is " + to_string(m.trial.status) +
                                ", not done: only a done trial has a network to export (`acas "
                                "tune status --study " +
                                store.path().string() + "`)");
  }
  m.runs = store.runs(trial);
  m.run = chosen_run(store, m, seed_index);
  m.counted = m.run.seed_index == m.trial.best_seed;

  const std::filesystem::path dir = run_directory(store.path(), {trial, m.run.seed_index});
  const std::vector<std::uint8_t> spec = read_file(task_spec_path(dir));
  m.spec = json::parse(spec.begin(), spec.end());
  m.training =
      train_config_from_json(m.spec.at("training"), task_spec_path(dir).string() + " /training");
  m.model_path = dir / "train" / "model.fmlp";
  const json& artifacts = m.run.result.at("artifacts");
  check_artifact(artifacts.at("model"), m.model_path, "trained model");
  check_artifact(artifacts.at("encounters"),
                 m.spec.at("evaluation").at("encounters").get<std::string>(), "evaluation set");
  m.model_sha256 = artifacts.at("model").at("sha256").get<std::string>();
  m.model = load_float_model(m.model_path);
  m.lookahead_s = run_lookahead_s(m.spec.at("evaluation"));
  return m;
}

std::uint8_t sealed_lookahead_s(const StudyStore& store, const TrialModel& m, unsigned requested) {
  if (requested != 0 && requested != m.lookahead_s) {
    throw std::invalid_argument(
        trial_name(store, m.trial.id) + " was evaluated with a look-ahead of " +
        std::to_string(m.lookahead_s) + " s, so --lookahead " + std::to_string(requested) +
        " would seal a blob the study did not measure; leave it out (the "
        "study's horizon is sealed)");
  }
  return m.lookahead_s;
}

json trial_provenance(const StudyStore& store, const TrialModel& m) {
  const StudyConfig config = load_study_config(store);
  json seeds = json::array();
  for (const RunRecord& r : m.runs) {
    json seed = {{"index", r.seed_index}, {"seed", r.seed}, {"status", to_string(r.status)}};
    if (r.status == RunStatus::kDone) {
      seed["metrics"] = r.metrics;
      seed["value"] = score(metrics_from_json(r.metrics), config.score).value;
    }
    seeds.push_back(seed);
  }
  const json& evaluation = m.spec.at("evaluation");
  return {
      {"study", {{"path", provenance_path(store.path())}, {"config_sha256", store.config_hash()}}},
      {"trial",
       {{"id", m.trial.id},
        {"origin", to_string(m.trial.origin)},
        {"parameters", parameters_json(config, m.trial)},
        {"value", m.trial.value ? json(*m.trial.value) : json()},
        {"best_seed", m.trial.best_seed},
        {"alert_variance", m.trial.alert_variance},
        {"unstable", m.trial.unstable}}},
      {"reward", m.spec.at("training").at("reward")},
      {"score", {{"targets", config.score.targets}, {"weights", config.score.weights}}},
      {"seeds", seeds},
      {"chosen_seed",
       {{"index", m.run.seed_index},
        {"seed", m.run.seed},
        {"counted", m.counted},
        {"model", {{"path", provenance_path(m.model_path)}, {"sha256", m.model_sha256}}},
        {"training_config_sha256", config_hash(m.training)}}},
      {"evaluation_set",
       {{"path", provenance_path(evaluation.at("encounters").get<std::string>())},
        {"sha256", m.run.result.at("artifacts").at("encounters").at("sha256")}}}};
}

}  // namespace acas::offline::tune
