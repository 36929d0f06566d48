// One SQLite file per study (schemas/tune.md, "Study file"): the resolved config and its hash,
// the trials (origin, parameters, status, value, stability, timings) and the runs, one per
// (trial, seed index), with their status, attempts, raw metrics and artifacts. Every change is
// one transaction, so a study killed at any moment reopens consistent; only the driver and the
// `acas tune` commands that add trials write it, tasks never do.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "offline/common/utc_time.h"

// SQLite's connection, declared as <sqlite3.h> declares it, so that the store's users do not
// include the library's header: only study_store.cc speaks SQL.
struct sqlite3;

namespace acas::offline::tune {

// PRAGMA user_version of a study file this toolchain writes and reads.
inline constexpr int kStudySchemaVersion = 1;

enum class TrialOrigin { kLhs, kEi, kSweep, kBox };
enum class RunStatus { kPending, kRunning, kDone, kFailed };  // trials use the same four
const char* to_string(TrialOrigin origin);
const char* to_string(RunStatus status);
TrialOrigin trial_origin_from_string(const std::string& name);
RunStatus run_status_from_string(const std::string& name);

struct RunRecord {
  std::int64_t trial = 0;
  int seed_index = 0;
  std::uint64_t seed = 0;
  RunStatus status = RunStatus::kPending;
  int attempts = 0;
  std::string job;         // executor's handle of the running attempt (Slurm job id)
  nlohmann::json metrics;  // raw Metrics (to_json), null until done
  nlohmann::json result;   // the task's result file: timings, artifacts with SHA-256
  std::string error;       // last failure
  std::string started_utc, finished_utc;
};

struct TrialRecord {
  std::int64_t id = 0;
  TrialOrigin origin = TrialOrigin::kLhs;
  Eigen::VectorXd parameters;
  RunStatus status = RunStatus::kPending;
  std::optional<double> value;  // best seed's score V, lower is better
  int best_seed = -1;
  double alert_variance = 0.0;
  bool unstable = false;
  nlohmann::json proposal;  // e.g. expected improvement when proposed
  std::string created_utc, started_utc, finished_utc;
};

class StudyStore {
 public:
  // Creates a new study file; refuses one that exists.
  static StudyStore create(const std::filesystem::path& path, const nlohmann::json& config,
                           const std::string& config_hash);
  // Opens an existing study: a missing file, one that is not SQLite, or one of another schema
  // version is refused with a message naming the file and what to do.
  static StudyStore open(const std::filesystem::path& path);

  StudyStore(StudyStore&& other) noexcept;
  StudyStore& operator=(StudyStore&& other) noexcept;
  StudyStore(const StudyStore&) = delete;
  StudyStore& operator=(const StudyStore&) = delete;
  ~StudyStore();

  const std::filesystem::path& path() const { return path_; }
  nlohmann::json config() const;
  std::string config_hash() const;
  void set_config(const nlohmann::json& config, const std::string& config_hash);

  // A new trial and its `seeds` pending runs (seed index k has training seed seeds[k]), in one
  // transaction; returns its id (1, 2, ...).
  std::int64_t add_trial(TrialOrigin origin, const Eigen::VectorXd& parameters,
                         const std::vector<std::uint64_t>& seeds,
                         const nlohmann::json& proposal = nlohmann::json::object());
  std::vector<TrialRecord> trials() const;
  TrialRecord trial(std::int64_t id) const;  // throws for an id that does not exist
  std::vector<RunRecord> runs(std::int64_t trial) const;
  std::vector<RunRecord> all_runs() const;

  void mark_trial_running(std::int64_t trial);
  void mark_run_running(std::int64_t trial, int seed_index, const std::string& job);
  // A failed attempt: back to pending, or failed once attempts reach max_attempts.
  void record_run_failure(std::int64_t trial, int seed_index, const std::string& error,
                          int max_attempts);
  void record_run_done(std::int64_t trial, int seed_index, const nlohmann::json& metrics,
                       const nlohmann::json& result);
  // Resume: runs left running by a killed driver go back to pending (attempts unchanged).
  void reset_run(std::int64_t trial, int seed_index);
  void finish_trial(std::int64_t trial, RunStatus status, std::optional<double> value,
                    int best_seed, double alert_variance, bool unstable);
  // Rescore: new values of done trials and the config they were scored with, in one transaction.
  struct Rescored {
    std::int64_t trial;
    double value;
    int best_seed;
  };
  void rescore(const std::vector<Rescored>& values, const nlohmann::json& config,
               const std::string& config_hash);

 private:
  StudyStore(std::filesystem::path path, sqlite3* db);
  struct Transaction;
  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

// A parameter vector as the study file and reports store it: a JSON array of numbers.
nlohmann::json vector_json(const Eigen::VectorXd& v);

}  // namespace acas::offline::tune
