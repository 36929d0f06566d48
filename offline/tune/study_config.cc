#include "offline/tune/study_config.h"

#include <stdexcept>

#include "offline/json_schema/json_schema.h"
#include "offline/sim/config_json.h"
#include "offline/tune/reward_space.h"
#include "offline/tune/study_schema.h"

namespace acas::offline::tune {

namespace {

using nlohmann::json;

const json& section(const json& j, const char* key) {
  static const json empty = json::object();
  return j.contains(key) ? j.at(key) : empty;
}

const char* to_string(ExecutorKind kind) {
  return kind == ExecutorKind::kSlurm ? "slurm" : "local";
}

void read_space(const json& document, optimize::SearchSpace& space) {
  if (!document.contains("parameters")) {
    return;
  }
  const json& parameters = document.at("parameters");
  space = {};
  space.lower.resize(static_cast<Eigen::Index>(parameters.size()));
  space.upper.resize(space.lower.size());
  Eigen::Index i = 0;
  for (const json& p : parameters) {
    space.names.push_back(p.at("name").get<std::string>());
    const bool rate = space.names.back() == "training_nmac_rate";
    space.lower(i) = p.value("lower", rate ? 0.0 : -1.0);
    space.upper(i) = p.value("upper", rate ? 0.95 : 0.0);
    ++i;
  }
}

void read_training(const json& document, const std::string& source,
                   const std::filesystem::path& base_dir, TrainConfig& training) {
  const json& t = document.at("training");
  if (t.is_string()) {
    const std::filesystem::path path = base_dir / t.get<std::string>();
    training = train_config_from_json(load_json_config(path, train_config_schema()), path.string());
  } else {
    training = train_config_from_json(t, source + " /training");
  }
}

}  // namespace

const json& study_config_schema() {
  static const json schema = json::parse(kTuneSchemaJson);
  return schema;
}

StudyConfig study_config_from_json(const json& document, const std::string& source,
                                   const std::filesystem::path& base_dir) {
  validate_json(document, study_config_schema(), source);
  StudyConfig c;
  c.space = reward_search_space();
  read_if_present(document, "seed", c.seed);
  read_training(document, source, base_dir, c.training);
  read_space(document, c.space);
  read_if_present(document, "initial_design", c.initial_design);
  read_if_present(document, "trials", c.trials);
  read_if_present(document, "concurrency", c.concurrency);
  read_if_present(document, "seeds_per_trial", c.seeds_per_trial);

  const json& evaluation = section(document, "evaluation");
  if (evaluation.contains("encounters")) {
    const std::filesystem::path path = evaluation.at("encounters").get<std::string>();
    c.evaluation.encounters = (path.is_absolute() ? path : base_dir / path).string();
  }
  const json& generate = section(evaluation, "generate");
  read_if_present(generate, "source", c.evaluation.source);
  read_if_present(generate, "count", c.evaluation.count);
  read_if_present(generate, "nominal_nmac_fraction", c.evaluation.nominal_nmac_fraction);
  read_if_present(generate, "seed", c.evaluation.seed);
  read_if_present(evaluation, "calibration_encounters", c.evaluation.calibration_encounters);
  read_if_present(evaluation, "lookahead_s", c.evaluation.lookahead_s);

  const json& score = section(document, "score");
  read_if_present(score, "targets", c.score.targets);
  read_if_present(score, "weights", c.score.weights);
  read_if_present(section(document, "stability"), "max_alert_variance", c.max_alert_variance);
  c.gates = gates_from_json(section(document, "gates"), c.gates);

  const json& proposer = section(document, "proposer");
  if (proposer.contains("pending")) {
    c.proposer.pending =
        optimize::pending_strategy_from_string(proposer.at("pending").get<std::string>());
  }
  read_if_present(proposer, "restarts", c.proposer.fit.restarts);
  read_if_present(proposer, "ei_candidates", c.proposer.ei.candidates);
  read_if_present(proposer, "ei_starts", c.proposer.ei.starts);
  read_if_present(proposer, "xi", c.proposer.ei.xi);
  c.gate_constraints = proposer.value("constraints", "none") == "gates";

  const json& executor = section(document, "executor");
  if (executor.contains("kind")) {
    c.executor.kind = executor.at("kind") == "slurm" ? ExecutorKind::kSlurm : ExecutorKind::kLocal;
  }
  read_if_present(executor, "max_attempts", c.executor.max_attempts);
  read_if_present(executor, "threads_per_task", c.executor.threads_per_task);
  read_if_present(section(executor, "local"), "processes", c.executor.processes);
  const json& slurm = section(executor, "slurm");
  read_if_present(slurm, "partition", c.executor.slurm.partition);
  read_if_present(slurm, "time_limit", c.executor.slurm.time_limit);
  read_if_present(slurm, "memory", c.executor.slurm.memory);
  read_if_present(slurm, "extra_args", c.executor.slurm.extra_args);
  read_if_present(slurm, "poll_seconds", c.executor.slurm.poll_seconds);

  // Rules the schema cannot express, reported the same way.
  auto fail = [&](const std::string& pointer, const std::string& what) {
    throw ConfigError(source + ": " + pointer + ": " + what);
  };
  try {
    validate(c.space);
  } catch (const std::invalid_argument& error) {
    fail("/parameters", std::string(error.what()) +
                            "; give each cost lower < upper in [-1, 0], the training NMAC rate "
                            "in [0, 0.95]");
  }
  for (std::size_t i = 0; i < c.space.names.size(); ++i) {
    const auto d = static_cast<Eigen::Index>(i);
    const bool rate = c.space.names[i] == "training_nmac_rate";
    const double lo = rate ? 0.0 : -1.0;
    const double hi = rate ? 0.95 : 0.0;
    const std::string where = "/parameters/" + std::to_string(i);
    if (c.space.lower(d) < lo || c.space.upper(d) > hi) {
      fail(where, c.space.names[i] + " must stay within [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "]");
    }
    if (rate && c.training.source.kind == EncounterSourceKind::kUniform) {
      fail(where,
           "training_nmac_rate is tuned, but the training config draws its episodes from the "
           "uniform generator; set its encounter_source kind to llcem or mix");
    }
  }
  if (c.initial_design > c.trials) {
    fail("/initial_design", "is larger than trials (" + std::to_string(c.trials) + ")");
  }
  try {
    validate(c.score);
  } catch (const std::invalid_argument& error) {
    fail("/score", error.what());
  }
  try {
    validate(c.proposer);
  } catch (const std::invalid_argument& error) {
    fail("/proposer", error.what());
  }
  if (c.gate_constraints) {
    const json limits = to_json(evaluation_gates(c.gates));
    for (const auto& [name, limit] : limits.items()) {
      if (limit.is_number() && !(limit.get<double>() > 0)) {
        fail("/gates/" + name,
             "is 0, which proposer.constraints \"gates\" cannot take on its log scale; give a "
             "limit > 0 or leave the gate out");
      }
    }
  }
  c.training.threads = c.executor.threads_per_task;
  return c;
}

json to_json(const StudyConfig& c) {
  json parameters = json::array();
  for (Eigen::Index i = 0; i < c.space.dimension(); ++i) {
    parameters.push_back({{"name", c.space.names[static_cast<std::size_t>(i)]},
                          {"lower", c.space.lower(i)},
                          {"upper", c.space.upper(i)}});
  }
  json evaluation = {{"generate",
                      {{"source", c.evaluation.source},
                       {"count", c.evaluation.count},
                       {"nominal_nmac_fraction", c.evaluation.nominal_nmac_fraction},
                       {"seed", c.evaluation.seed}}},
                     {"calibration_encounters", c.evaluation.calibration_encounters}};
  if (!c.evaluation.encounters.empty()) {
    evaluation["encounters"] = c.evaluation.encounters;
  }
  // Written only when set, so that a study made before the look-ahead keeps its config hash and
  // resumes.
  if (c.evaluation.lookahead_s != 0) {
    evaluation["lookahead_s"] = c.evaluation.lookahead_s;
  }
  const SlurmOptions& s = c.executor.slurm;
  json proposer = {{"pending", to_string(c.proposer.pending)},
                   {"restarts", c.proposer.fit.restarts},
                   {"ei_candidates", c.proposer.ei.candidates},
                   {"ei_starts", c.proposer.ei.starts},
                   {"xi", c.proposer.ei.xi}};
  // Written only when on, so that a study made before the option keeps its config hash.
  if (c.gate_constraints) {
    proposer["constraints"] = "gates";
  }
  return {{"seed", c.seed},
          {"training", offline::to_json(c.training)},
          {"parameters", parameters},
          {"initial_design", c.initial_design},
          {"trials", c.trials},
          {"concurrency", c.concurrency},
          {"seeds_per_trial", c.seeds_per_trial},
          {"evaluation", evaluation},
          {"score", {{"targets", c.score.targets}, {"weights", c.score.weights}}},
          {"stability", {{"max_alert_variance", c.max_alert_variance}}},
          {"gates", to_json(c.gates)},
          {"proposer", proposer},
          {"executor",
           {{"kind", to_string(c.executor.kind)},
            {"max_attempts", c.executor.max_attempts},
            {"threads_per_task", c.executor.threads_per_task},
            {"local", {{"processes", c.executor.processes}}},
            {"slurm",
             {{"partition", s.partition},
              {"time_limit", s.time_limit},
              {"memory", s.memory},
              {"extra_args", s.extra_args},
              {"poll_seconds", s.poll_seconds}}}}}};
}

TrainConfig run_training_config(const StudyConfig& config, const Eigen::VectorXd& parameters,
                                std::size_t seed_index) {
  optimize::check_point(config.space, parameters, "run parameters");
  TrainConfig t = config.training;
  t.seed = config.training.seed + seed_index;
  for (Eigen::Index i = 0; i < config.space.dimension(); ++i) {
    const std::string& name = config.space.names[static_cast<std::size_t>(i)];
    double& value = name == "alert"                ? t.reward.alert
                    : name == "reversal"           ? t.reward.reversal
                    : name == "combined_opening"   ? t.reward.combined_opening
                    : name == "training_nmac_rate" ? t.source.nmac_rate
                                                   : t.reward.cease_alert;
    value = parameters(i);
  }
  return t;
}

}  // namespace acas::offline::tune
