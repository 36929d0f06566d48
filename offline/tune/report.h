// `acas tune report` (schemas/tune.md, "Report"): the paper's tables of a study (the best trials
// with the metrics of the seed each is counted by, their reward parameters, the alert rate of
// every seed with its variance and the stability flag) and the data of its plots: the objective
// by iteration, slices of the surrogate refitted on the done trials, the metrics of every trial.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "offline/eval/evaluate.h"
#include "offline/tune/study_config.h"
#include "offline/tune/study_store.h"

namespace acas::offline::tune {

struct ReportTrial {
  TrialRecord trial;
  std::vector<RunRecord> runs;
  std::optional<Metrics> counted;  // the metrics of the seed the trial's value is (done trials)
};

struct StudyReport {
  std::string study;
  StudyConfig config;
  std::vector<ReportTrial> trials;  // by id: the order the study created them in
};

StudyReport load_study_report(const StudyStore& store);

// The done trials, best (lowest value) first, at most `top`.
std::vector<const ReportTrial*> best_trials(const StudyReport& report, std::size_t top);

// The three tables, aligned plain text.
void print_report(const StudyReport& report, std::size_t top, std::ostream& out);

// Each trial's value by iteration (NaN where it failed or is not done) and the best so far.
struct ObjectiveTrace {
  std::vector<double> iteration, value, best_so_far;
};
ObjectiveTrace objective_trace(const StudyReport& report);

// The surrogate's mean and standard deviation along one parameter, the others held at the best
// trial's values.
struct SurrogateSlice {
  std::string parameter;
  std::vector<double> x, mean, sd;
  double best_x = 0.0, best_value = 0.0;
  std::int64_t best_trial = 0;
};
// The Gaussian process fitted as the proposer fits it (the config's fit options, the study's
// seed) on the done trials; empty with fewer than 2 of them.
std::vector<SurrogateSlice> surrogate_slices(const StudyReport& report, std::size_t points);

}  // namespace acas::offline::tune
