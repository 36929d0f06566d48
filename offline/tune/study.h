// The study driver (schemas/tune.md, "Study file"): keeps `concurrency` trials in flight, each
// trial being seeds_per_trial runs on an executor; proposes the next trial from the completed
// ones (with the running ones pending) once the initial Latin hypercube is done; scores each
// trial by its best seed and flags unstable ones. State lives in the study file only, so a killed
// driver resumes: done runs are kept, running ones restart from their Trainer checkpoint.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "offline/eval/evaluate.h"
#include "offline/tune/study_config.h"
#include "offline/tune/study_store.h"

namespace acas::offline::tune {

// SHA-256 (hex) of the resolved config's JSON.
std::string study_config_hash(const StudyConfig& config);
// The study's config as stored (validated again: a file edited by hand is refused clearly).
StudyConfig load_study_config(const StudyStore& store);

// A new study file: the resolved config, the evaluation set generated into the study's
// directory when the config names none, and the initial design as pending trials.
StudyStore create_study(const std::filesystem::path& study, const StudyConfig& config);

// Runs the study to the end (every trial done or failed). `program`: the acas binary tasks run.
// Progress lines go to `log`. Throws std::runtime_error; the study file stays consistent.
void run_study(StudyStore& store, const std::string& program, std::ostream& log);

// A trial's result from its runs under `score`: the best done seed's V, the population variance
// of the done seeds' P(Alert); nullopt value when no run is done.
struct TrialScore {
  std::optional<double> value;
  int best_seed = -1;
  double alert_variance = 0.0;
};
TrialScore score_trial(const std::vector<RunRecord>& runs, const ScoreConfig& score);

// New targets and weights: every done trial's value recomputed from its stored metrics (nothing
// runs) and the config updated, in one transaction. Returns the number of trials rescored.
std::size_t rescore_study(StudyStore& store, const ScoreConfig& score);

// The paper's hand overrides, queued as pending trials (a later resume runs them); return the
// new trial ids. Trial ids that do not exist are refused before anything is written.
std::vector<std::int64_t> add_sweep(StudyStore& store, std::int64_t from, std::int64_t to,
                                    std::size_t count, bool include_ends);
std::vector<std::int64_t> add_box(StudyStore& store, std::int64_t center,
                                  const std::vector<double>& half_widths, std::size_t count,
                                  std::uint64_t seed);

}  // namespace acas::offline::tune
