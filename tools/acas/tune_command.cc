// `acas tune`: reward-tuning studies (offline/tune, schemas/tune.md): run, resume, status,
// rescore, the paper's hand overrides (sweep, box), the report (tables and plots), and `task`,
// the one run an executor starts.
#include <unistd.h>

#include <iomanip>
#include <iostream>
#include <sstream>

#include "offline/json_schema/json_schema.h"
#include "offline/tune/executor.h"
#include "offline/tune/report.h"
#include "offline/tune/study.h"
#include "offline/tune/study_task.h"
#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"
#ifdef ACAS_HAVE_STUDY_PLOTS
#include "offline/plot/study_plots.h"
#endif

namespace acas::cli {
namespace {

namespace tune = offline::tune;

struct TuneArgs {
  std::string config, study;
  std::int64_t trial = 0, from = 0, to = 0, around = 0;
  int seed = 0;
  std::size_t count = 0;
  bool include_ends = false;
  bool check_only = false;  // run --check: validate the config, create nothing
  std::uint64_t box_seed = 1;
  std::vector<double> targets, weights, half_widths;
  std::size_t top = 10;
  std::string plots;  // empty: <study>.plots
};

// The binary the executors start tasks with: this one.
std::string self_path() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) {
    throw std::runtime_error("cannot find the acas binary (/proc/self/exe): " + error.message());
  }
  return self.string();
}

// What `run --check` found: the study the config describes, before anyone commits hours to it.
void print_check(const TuneArgs& a, const tune::StudyConfig& c) {
  const tune::StudyEvaluation& e = c.evaluation;
  std::cout << a.config << ": valid; " << c.trials << " trials (" << c.initial_design
            << " initial), " << c.seeds_per_trial << " seeds each, " << c.concurrency
            << " at a time\nevaluation: "
            << (e.encounters.empty() ? e.source + ", " + std::to_string(e.count) +
                                           " encounters, seed " + std::to_string(e.seed)
                                     : e.encounters)
            << "; look-ahead "
            << (e.lookahead_s == 0 ? std::string("none") : std::to_string(e.lookahead_s) + " s")
            << "\nproposer: expected improvement"
            << (c.gate_constraints ? " times the probability that the evaluation gates hold" : "")
            << ", pending points " << offline::optimize::to_string(c.proposer.pending)
            << "\ngates: " << tune::to_json(c.gates).dump() << "\nnothing created; " << a.study
            << (std::filesystem::exists(a.study) ? " exists, so `acas tune run` would refuse it"
                                                 : " does not exist yet")
            << "\n";
}

void run_new(const TuneArgs& a) {
  const nlohmann::json document = offline::load_json_config(a.config, tune::study_config_schema());
  const tune::StudyConfig config = tune::study_config_from_json(
      document, a.config, std::filesystem::path(a.config).parent_path());
  // Refuse an executor that cannot run here (no sbatch) before the study file exists.
  tune::make_executor(config.executor, self_path(), a.study);
  if (a.check_only) {
    print_check(a, config);
    return;
  }
  tune::StudyStore store = tune::create_study(a.study, config);
  write_provenance_file(tune::study_directory(a.study), {{"config", file_reference(a.config)}});
  std::cout << "acas tune: created " << a.study << " (" << config.initial_design
            << " initial trials, " << config.trials << " in all, " << config.seeds_per_trial
            << " seeds each)\n";
  tune::run_study(store, self_path(), std::cout);
}

void run_resume(const TuneArgs& a) {
  tune::StudyStore store = tune::StudyStore::open(a.study);
  tune::run_study(store, self_path(), std::cout);
}

std::string fixed(double v, int digits) {
  std::ostringstream out;
  out << std::setprecision(digits) << v;
  return out.str();
}

void print_status(const TuneArgs& a) {
  const tune::StudyStore store = tune::StudyStore::open(a.study);
  const tune::StudyConfig config = tune::load_study_config(store);
  std::cout << std::left << std::setw(6) << "trial" << std::setw(7) << "origin";
  for (const std::string& name : config.space.names) {
    std::cout << std::setw(12) << name;
  }
  std::cout << std::setw(9) << "status" << std::setw(7) << "runs" << std::setw(12) << "value"
            << std::setw(6) << "best" << std::setw(11) << "alert var"
            << "flag\n";
  for (const tune::TrialRecord& t : store.trials()) {
    const std::vector<tune::RunRecord> runs = store.runs(t.id);
    const auto done = std::count_if(runs.begin(), runs.end(), [](const tune::RunRecord& r) {
      return r.status == tune::RunStatus::kDone;
    });
    std::cout << std::setw(6) << t.id << std::setw(7) << tune::to_string(t.origin);
    for (Eigen::Index i = 0; i < t.parameters.size(); ++i) {
      std::cout << std::setw(12) << fixed(t.parameters(i), 4);
    }
    std::cout << std::setw(9) << tune::to_string(t.status) << std::setw(7)
              << (std::to_string(done) + "/" + std::to_string(runs.size())) << std::setw(12)
              << (t.value ? fixed(*t.value, 5) : "-") << std::setw(6)
              << (t.best_seed >= 0 ? std::to_string(t.best_seed) : "-") << std::setw(11)
              << fixed(t.alert_variance, 3) << (t.unstable ? "unstable" : "") << "\n";
  }
}

void run_rescore(const TuneArgs& a) {
  tune::StudyStore store = tune::StudyStore::open(a.study);
  offline::ScoreConfig score = tune::load_study_config(store).score;
  if (!a.targets.empty()) {
    std::copy(a.targets.begin(), a.targets.end(), score.targets.begin());
  }
  if (!a.weights.empty()) {
    std::copy(a.weights.begin(), a.weights.end(), score.weights.begin());
  }
  const std::size_t n = tune::rescore_study(store, score);
  std::cout << "acas tune: rescored " << n << " trials from their stored metrics\n";
}

// The tables; then the plots where cairo is built, by default in <study>.plots beside the study.
void run_report(const TuneArgs& a) {
  const tune::StudyStore store = tune::StudyStore::open(a.study);
  const tune::StudyReport report = tune::load_study_report(store);
  tune::print_report(report, a.top, std::cout);
#ifdef ACAS_HAVE_STUDY_PLOTS
  const std::string dir = a.plots.empty() ? a.study + ".plots" : a.plots;
  for (const std::filesystem::path& file : offline::plot::write_study_plots(report, dir)) {
    std::cout << "wrote " << file.string() << "\n";
  }
#else
  if (!a.plots.empty()) {
    throw std::invalid_argument(
        "--plots: this acas was built without cairo (libcairo2-dev), so it draws no plots; the "
        "tables above are the report");
  }
#endif
}

void run_task(const TuneArgs& a) {
  // SIGTERM (Slurm's time limit, scancel) or Ctrl-C: checkpoint, exit non-zero; the executor
  // retries and the retry continues from the checkpoint.
  const std::atomic<bool>* stop = stop_on_signals();
  const std::filesystem::path dir = tune::run_directory(a.study, {a.trial, a.seed});
  if (!std::filesystem::exists(tune::task_spec_path(dir))) {
    throw std::invalid_argument(a.study + ": trial " + std::to_string(a.trial) + " seed " +
                                std::to_string(a.seed) + " has no task (" +
                                tune::task_spec_path(dir).string() +
                                "); tasks are started by `acas tune run|resume`");
  }
  if (!tune::run_task(dir, stop)) {
    throw std::runtime_error("interrupted; checkpoint written in " + dir.string());
  }
}

void print_added(const std::vector<std::int64_t>& ids, const std::string& study) {
  std::cout << "acas tune: added trials";
  for (const std::int64_t id : ids) {
    std::cout << " " << id;
  }
  std::cout << "; `acas tune resume --study " << study << "` runs them\n";
}

CLI::App* study_option(CLI::App* cmd, TuneArgs& a) {
  cmd->add_option("--study", a.study, "Study file (SQLite)")->required();
  return cmd;
}

}  // namespace

void add_tune_commands(CLI::App& app) {
  auto* tune_cmd = app.add_subcommand("tune", "Reward-tuning studies (schemas/tune.md)");
  tune_cmd->require_subcommand(1);
  auto a = std::make_shared<TuneArgs>();

  auto* run = study_option(tune_cmd->add_subcommand("run", "Start a study and run it"), *a);
  run->add_option("--config", a->config, "Study config (schemas/tune.schema.json)")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_flag("--check", a->check_only,
                "Validate the config and print the study it describes; create and run nothing");
  run->callback([a] { run_new(*a); });

  study_option(tune_cmd->add_subcommand("resume", "Continue a study (after a kill, or new trials)"),
               *a)
      ->callback([a] { run_resume(*a); });
  study_option(tune_cmd->add_subcommand("status", "The trials of a study"), *a)->callback([a] {
    print_status(*a);
  });

  auto* rescore =
      study_option(tune_cmd->add_subcommand("rescore",
                                            "Recompute every trial's value under new targets and "
                                            "weights, from the stored metrics"),
                   *a);
  rescore->add_option("--targets", a->targets, "P(NMAC),P(Alert),P(Reversal) targets")
      ->expected(3)
      ->delimiter(',');
  rescore->add_option("--weights", a->weights, "Their weights")->expected(3)->delimiter(',');
  rescore->callback([a] { run_rescore(*a); });

  auto* report =
      study_option(tune_cmd->add_subcommand("report",
                                            "The best trials, their parameters and seeds' alert "
                                            "rates (the paper's tables), and plots"),
                   *a);
  report->add_option("--top", a->top, "Trials in the tables")->check(CLI::PositiveNumber);
  report->add_option("--plots", a->plots,
                     "Directory for the PNG plots (default: STUDY.plots beside the study)");
  report->callback([a] { run_report(*a); });

  auto* task = study_option(tune_cmd->add_subcommand("task", "One run (started by executors)"), *a);
  task->add_option("--trial", a->trial, "Trial id")->required();
  task->add_option("--seed", a->seed, "Seed index")->required()->check(CLI::NonNegativeNumber);
  task->callback([a] { run_task(*a); });

  auto* sweep = study_option(
      tune_cmd->add_subcommand("sweep", "Add N trials evenly spaced between two trials"), *a);
  sweep->add_option("--from", a->from, "Trial id")->required();
  sweep->add_option("--to", a->to, "Trial id")->required();
  sweep->add_option("--count", a->count, "Points")->required()->check(CLI::PositiveNumber);
  sweep->add_flag("--include-ends", a->include_ends, "Also the two ends");
  sweep->callback([a] {
    tune::StudyStore store = tune::StudyStore::open(a->study);
    print_added(tune::add_sweep(store, a->from, a->to, a->count, a->include_ends), a->study);
  });

  auto* box = study_option(
      tune_cmd->add_subcommand("box", "Add N Latin-hypercube trials in a box around a trial"), *a);
  box->add_option("--around", a->around, "Trial id")->required();
  box->add_option("--half-widths", a->half_widths, "One per parameter")->required()->delimiter(',');
  box->add_option("--count", a->count, "Points")->required()->check(CLI::PositiveNumber);
  box->add_option("--seed", a->box_seed, "Seed of the design");
  box->callback([a] {
    tune::StudyStore store = tune::StudyStore::open(a->study);
    print_added(tune::add_box(store, a->around, a->half_widths, a->count, a->box_seed), a->study);
  });
}

}  // namespace acas::cli
