#include "offline/tune/study.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <set>
#include <stdexcept>

#include "offline/common/atomic_file.h"
#include "offline/common/counter_rng.h"
#include "offline/common/digest.h"
#include "offline/llcem/generator.h"
#include "offline/optimize/latin_hypercube.h"
#include "offline/sim/config_json.h"
#include "offline/sim/encounter_file.h"
#include "offline/sim/uniform_generator.h"
#include "offline/tune/executor.h"
#include "offline/tune/overrides.h"
#include "offline/tune/study_task.h"

namespace acas::offline::tune {

namespace {

using nlohmann::json;

// Maximin over this many Latin hypercubes for the initial design.
constexpr int kDesignCandidates = 20;

// Every trial trains seed index k with the same seed (common random numbers): differences
// between trials come from their reward costs, not from luckier seeds.
std::vector<std::uint64_t> run_seeds(const StudyConfig& c) {
  std::vector<std::uint64_t> seeds;
  for (std::size_t k = 0; k < c.seeds_per_trial; ++k) {
    seeds.push_back(c.training.seed + k);
  }
  return seeds;
}

bool is_optimizer_trial(const TrialRecord& t) {
  return t.origin == TrialOrigin::kLhs || t.origin == TrialOrigin::kEi;
}

bool is_terminal(RunStatus s) {
  return s == RunStatus::kDone || s == RunStatus::kFailed;
}

// Gate measurements below this share of their limit are taken at it: so far inside the gate their
// differences say nothing about whether it holds, and a measured 0 has no logarithm.
constexpr double kConstraintFloor = 1e-3;

// The evaluation gates as the proposer's constraints, from each done trial's counted seed, on a
// log scale: the measurements span decades (P(Reversal) from 1e-5 to 0.5 across one study), and
// the logarithm is the smoother function for a Gaussian process to model.
std::vector<optimize::OutcomeConstraint> constraints_from_gates(
    const StudyStore& store, const ExportGates& gates,
    const std::vector<const TrialRecord*>& done) {
  std::vector<optimize::OutcomeConstraint> constraints;
  for (std::size_t i = 0; i < done.size(); ++i) {
    std::optional<Metrics> counted;
    for (const RunRecord& r : store.runs(done[i]->id)) {
      if (r.seed_index == done[i]->best_seed) {
        counted = metrics_from_json(r.metrics);
      }
    }
    const std::vector<GateResult> results = check_gates(gates, {counted, 0.0, std::nullopt});
    for (std::size_t k = 0; k < results.size(); ++k) {
      const double limit = results[k].limit.get<double>();
      if (i == 0) {
        constraints.push_back({results[k].name,
                               Eigen::VectorXd(static_cast<Eigen::Index>(done.size())),
                               std::log(limit)});
      }
      constraints[k].completed(static_cast<Eigen::Index>(i)) =
          std::log(std::max(results[k].value.get<double>(), limit * kConstraintFloor));
    }
  }
  return constraints;
}

class Driver {
 public:
  Driver(StudyStore& store, const std::string& program, std::ostream& log)
      : store_(store),
        config_(load_study_config(store)),
        log_(log),
        executor_(make_executor(config_.executor, program, store.path())) {}

  void run() {
    recover();
    for (;;) {
      fill();
      if (executor_->in_flight() == 0) {
        break;
      }
      for (const TaskEnded& ended : executor_->wait()) {
        ingest(ended);
      }
    }
    const std::vector<TrialRecord> trials = store_.trials();
    const auto optimizer = std::count_if(trials.begin(), trials.end(), is_optimizer_trial);
    if (static_cast<std::size_t>(optimizer) < config_.trials) {
      throw std::runtime_error(store_.path().string() +
                               ": fewer than 2 trials succeeded, so the surrogate cannot "
                               "propose; see the runs' task.out (`acas tune status`)");
    }
    log_ << "study complete: " << trials.size() << " trials\n";
  }

 private:
  // Runs a killed driver left running: adopted where the executor still tracks them, taken as
  // done where their result file was written, otherwise pending again (their Trainer checkpoint
  // makes the rerun continue rather than restart).
  void recover() {
    for (const RunRecord& r : store_.all_runs()) {
      if (r.status != RunStatus::kRunning) {
        continue;
      }
      const TaskId task{r.trial, r.seed_index};
      if (executor_->adopt(task, r.job)) {
        in_flight_.insert(task);
      } else if (std::filesystem::exists(result_path(run_directory(store_.path(), task)))) {
        ingest({task, "finished while the driver was away"});
      } else {
        store_.reset_run(r.trial, r.seed_index);
        log_ << "trial " << r.trial << " seed " << r.seed_index << ": resumes\n";
      }
    }
    for (const TrialRecord& t : store_.trials()) {
      if (t.status == RunStatus::kRunning) {
        finish_if_complete(t.id);
      }
    }
  }

  // Keeps `concurrency` trials in flight: their pending runs submitted, then pending trials
  // (initial design, hand overrides) started, then new ones proposed.
  void fill() {
    std::size_t running = 0;
    for (const TrialRecord& t : store_.trials()) {
      if (t.status == RunStatus::kRunning) {
        submit_pending_runs(t.id);
        ++running;
      }
    }
    while (running < config_.concurrency) {
      const std::vector<TrialRecord> trials = store_.trials();
      const auto pending = std::find_if(trials.begin(), trials.end(), [](const TrialRecord& t) {
        return t.status == RunStatus::kPending;
      });
      std::int64_t next = 0;
      if (pending != trials.end()) {
        next = pending->id;
      } else if (const std::optional<std::int64_t> proposed = propose_trial(trials)) {
        next = *proposed;
      } else {
        return;
      }
      store_.mark_trial_running(next);
      submit_pending_runs(next);
      ++running;
    }
  }

  std::optional<std::int64_t> propose_trial(const std::vector<TrialRecord>& trials) {
    const auto optimizer = std::count_if(trials.begin(), trials.end(), is_optimizer_trial);
    if (static_cast<std::size_t>(optimizer) >= config_.trials) {
      return std::nullopt;
    }
    std::vector<const TrialRecord*> done, pending;
    for (const TrialRecord& t : trials) {
      if (t.status == RunStatus::kDone && t.value) {
        done.push_back(&t);
      } else if (!is_terminal(t.status)) {
        pending.push_back(&t);
      }
    }
    if (done.size() < 2) {
      return std::nullopt;  // wait for the initial design
    }
    const Eigen::Index d = config_.space.dimension();
    Eigen::MatrixXd x(static_cast<Eigen::Index>(done.size()), d);
    Eigen::VectorXd y(x.rows());
    for (std::size_t i = 0; i < done.size(); ++i) {
      x.row(static_cast<Eigen::Index>(i)) = done[i]->parameters.transpose();
      y(static_cast<Eigen::Index>(i)) = *done[i]->value;
    }
    Eigen::MatrixXd p(static_cast<Eigen::Index>(pending.size()), d);
    for (std::size_t i = 0; i < pending.size(); ++i) {
      p.row(static_cast<Eigen::Index>(i)) = pending[i]->parameters.transpose();
    }
    const std::uint64_t seed = CounterRng(config_.seed, trials.size()).next();
    const optimize::Proposal proposal = optimize::propose(
        config_.space, x, y, p, 1, config_.proposer, seed,
        config_.gate_constraints
            ? constraints_from_gates(store_, evaluation_gates(config_.gates), done)
            : std::vector<optimize::OutcomeConstraint>{});
    const Eigen::VectorXd point = proposal.points.row(0).transpose();
    json record = {{"expected_improvement", proposal.expected_improvement(0)},
                   {"completed", done.size()},
                   {"pending", pending.size()},
                   {"seed", seed}};
    if (config_.gate_constraints) {
      record["gate_feasibility"] = proposal.feasibility(0);
    }
    const std::int64_t id = store_.add_trial(TrialOrigin::kEi, point, run_seeds(config_), record);
    log_ << "trial " << id << " (ei): proposed " << vector_json(point).dump() << " from "
         << done.size() << " done, " << pending.size() << " pending";
    if (config_.gate_constraints) {
      log_ << std::setprecision(3) << ", P(gates hold) " << proposal.feasibility(0);
    }
    log_ << std::endl;
    return id;
  }

  void submit_pending_runs(std::int64_t trial) {
    const TrialRecord t = store_.trial(trial);
    std::vector<int> seeds;
    for (const RunRecord& r : store_.runs(trial)) {
      if (r.status == RunStatus::kPending && !in_flight_.contains({trial, r.seed_index})) {
        write_task_spec(t, r);
        seeds.push_back(r.seed_index);
      }
    }
    if (seeds.empty()) {
      return;
    }
    const std::vector<std::string> jobs = executor_->submit(trial, seeds);
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      store_.mark_run_running(trial, seeds[i], jobs[i]);
      in_flight_.insert({trial, seeds[i]});
    }
  }

  void write_task_spec(const TrialRecord& t, const RunRecord& r) {
    const std::filesystem::path dir = run_directory(store_.path(), {t.id, r.seed_index});
    std::filesystem::create_directories(dir);
    const json spec = {
        {"trial", t.id},
        {"seed_index", r.seed_index},
        {"parameters", vector_json(t.parameters)},
        {"training", to_json(run_training_config(config_, t.parameters,
                                                 static_cast<std::size_t>(r.seed_index)))},
        {"evaluation",
         {{"encounters", config_.evaluation.encounters},
          {"calibration_encounters", config_.evaluation.calibration_encounters},
          {"calibration_seed", config_.training.evaluation.seed + 1},
          {"lookahead_s", config_.evaluation.lookahead_s}}}};
    write_file_atomically(task_spec_path(dir), spec.dump(2) + "\n");
  }

  void ingest(const TaskEnded& ended) {
    in_flight_.erase(ended.task);
    const auto [trial, k] = ended.task;
    const std::filesystem::path dir = run_directory(store_.path(), ended.task);
    const std::filesystem::path result_file = result_path(dir);
    if (std::filesystem::exists(result_file)) {
      const std::vector<std::uint8_t> bytes = read_file(result_file);
      const json result = json::parse(bytes.begin(), bytes.end());
      store_.record_run_done(trial, k, result.at("metrics"), result);
      const Metrics m = metrics_from_json(result.at("metrics"));
      const Reweighted& r = m.reweighted;
      log_ << std::setprecision(4) << "trial " << trial << " seed " << k
           << ": done, re-weighted P(NMAC) " << r.p[kNmac].value << " [" << r.p[kNmac].lo << ", "
           << r.p[kNmac].hi << "] P(Alert) " << r.p[kAlert].value << " P(Reversal) "
           << r.p[kReversal].value << "\n";
    } else {
      store_.record_run_failure(trial, k,
                                ended.how + " without a result; see " + (dir / "task.out").string(),
                                config_.executor.max_attempts);
      log_ << "trial " << trial << " seed " << k << ": failed (" << ended.how << ")\n";
    }
    finish_if_complete(trial);
    log_.flush();  // a reader of the log (a test, tail -f) sees each event as it is recorded
  }

  void finish_if_complete(std::int64_t trial) {
    const std::vector<RunRecord> runs = store_.runs(trial);
    if (!std::all_of(runs.begin(), runs.end(),
                     [](const RunRecord& r) { return is_terminal(r.status); })) {
      return;
    }
    const TrialScore s = score_trial(runs, config_.score);
    const bool unstable = s.alert_variance > config_.max_alert_variance;
    store_.finish_trial(trial, s.value ? RunStatus::kDone : RunStatus::kFailed, s.value,
                        s.best_seed, s.alert_variance, unstable);
    log_ << std::setprecision(4) << "trial " << trial << ": "
         << (s.value ? "V = " + std::to_string(*s.value) : std::string("failed"))
         << ", alert variance " << s.alert_variance << (unstable ? " (unstable)" : "") << "\n";
  }

  StudyStore& store_;
  StudyConfig config_;
  std::ostream& log_;
  std::unique_ptr<Executor> executor_;
  std::set<TaskId> in_flight_;
};

}  // namespace

std::string study_config_hash(const StudyConfig& config) {
  return sha256_hex(to_json(config).dump());
}

StudyConfig load_study_config(const StudyStore& store) {
  return study_config_from_json(store.config(), store.path().string() + " (stored config)", "/");
}

StudyStore create_study(const std::filesystem::path& study, const StudyConfig& config) {
  if (std::filesystem::exists(study)) {
    throw std::runtime_error(study.string() +
                             " exists: continue it with `acas tune resume --study " +
                             study.string() + "`, or name a new study file");
  }
  StudyConfig c = config;
  if (c.evaluation.encounters.empty()) {
    const std::filesystem::path dir = study_directory(study);
    std::filesystem::create_directories(dir);
    const std::filesystem::path path = dir / "eval.enc";
    const bool llcem = c.evaluation.source == "llcem";
    EncounterSet set;
    set.metadata = {{"generator", c.evaluation.source},
                    {"count", c.evaluation.count},
                    {"nominal_nmac_fraction", c.evaluation.nominal_nmac_fraction},
                    {"dynamics", to_json(c.training.dynamics)},
                    {"created_utc", utc_now()},
                    {"made_by", "acas tune run"}};
    GeneratedSet generated;
    if (llcem) {
      llcem::LlcemSet drawn = llcem::generate_llcem_set(
          "", llcem::LlcemConfig{}, c.training.dynamics, c.evaluation.count,
          c.evaluation.nominal_nmac_fraction, c.evaluation.seed, 0);
      generated = std::move(drawn.generated);
      set.metadata["dynamics"] = to_json(drawn.dynamics);  // speed limit raised for the model
      set.metadata["llcem"] = std::move(drawn.metadata);
    } else {
      generated =
          generate_uniform_set(c.training.encounters, c.training.dynamics, c.evaluation.count,
                               c.evaluation.nominal_nmac_fraction, c.evaluation.seed, 0);
      set.metadata["encounters"] = to_json(c.training.encounters);
    }
    set.source = llcem ? EncounterSource::kLlcem : EncounterSource::kUniform;
    set.seed = c.evaluation.seed;
    set.candidates = generated.candidates;
    set.nominal_nmac_candidates = generated.nominal_nmac_candidates;
    set.encounters = std::move(generated.encounters);
    save_encounter_set(set, path);
    c.evaluation.encounters = path.string();
  } else {
    load_encounter_set(c.evaluation.encounters);  // refuse a bad set before the study exists
  }
  StudyStore store = StudyStore::create(study, to_json(c), study_config_hash(c));
  const Eigen::MatrixXd design = optimize::latin_hypercube(
      c.space, static_cast<Eigen::Index>(c.initial_design), c.seed, kDesignCandidates);
  for (Eigen::Index i = 0; i < design.rows(); ++i) {
    store.add_trial(TrialOrigin::kLhs, design.row(i).transpose(), run_seeds(c));
  }
  return store;
}

void run_study(StudyStore& store, const std::string& program, std::ostream& log) {
  Driver(store, program, log).run();
}

TrialScore score_trial(const std::vector<RunRecord>& runs, const ScoreConfig& score_config) {
  TrialScore s;
  std::vector<double> alerts;
  for (const RunRecord& r : runs) {
    if (r.status != RunStatus::kDone) {
      continue;
    }
    const Metrics m = metrics_from_json(r.metrics);
    const double v = score(m, score_config).value;
    if (!s.value || v < *s.value) {
      s.value = v;
      s.best_seed = r.seed_index;
    }
    alerts.push_back(m.reweighted.p[kAlert].value);
  }
  if (!alerts.empty()) {
    double mean = 0.0;
    for (const double a : alerts) {
      mean += a / static_cast<double>(alerts.size());
    }
    for (const double a : alerts) {
      s.alert_variance += (a - mean) * (a - mean) / static_cast<double>(alerts.size());
    }
  }
  return s;
}

std::size_t rescore_study(StudyStore& store, const ScoreConfig& score) {
  validate(score);
  StudyConfig config = load_study_config(store);
  config.score = score;
  std::vector<StudyStore::Rescored> values;
  for (const TrialRecord& t : store.trials()) {
    if (t.status != RunStatus::kDone) {
      continue;
    }
    const TrialScore s = score_trial(store.runs(t.id), score);
    values.push_back({t.id, *s.value, s.best_seed});
  }
  store.rescore(values, to_json(config), study_config_hash(config));
  return values.size();
}

std::vector<std::int64_t> add_sweep(StudyStore& store, std::int64_t from, std::int64_t to,
                                    std::size_t count, bool include_ends) {
  const StudyConfig config = load_study_config(store);
  const Eigen::MatrixXd points =
      linear_sweep(config.space, store.trial(from).parameters, store.trial(to).parameters,
                   static_cast<Eigen::Index>(count), include_ends);
  std::vector<std::int64_t> ids;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    ids.push_back(store.add_trial(TrialOrigin::kSweep, points.row(i).transpose(), run_seeds(config),
                                  {{"from", from}, {"to", to}}));
  }
  return ids;
}

std::vector<std::int64_t> add_box(StudyStore& store, std::int64_t center,
                                  const std::vector<double>& half_widths, std::size_t count,
                                  std::uint64_t seed) {
  const StudyConfig config = load_study_config(store);
  if (static_cast<Eigen::Index>(half_widths.size()) != config.space.dimension()) {
    throw std::invalid_argument("box: " + std::to_string(half_widths.size()) + " half widths for " +
                                std::to_string(config.space.dimension()) +
                                " parameters; give one per parameter");
  }
  const Eigen::VectorXd widths = Eigen::Map<const Eigen::VectorXd>(
      half_widths.data(), static_cast<Eigen::Index>(half_widths.size()));
  const Eigen::MatrixXd points = box_samples(config.space, store.trial(center).parameters, widths,
                                             static_cast<Eigen::Index>(count), seed);
  std::vector<std::int64_t> ids;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    ids.push_back(store.add_trial(TrialOrigin::kBox, points.row(i).transpose(), run_seeds(config),
                                  {{"around", center}, {"half_widths", half_widths}}));
  }
  return ids;
}

}  // namespace acas::offline::tune
