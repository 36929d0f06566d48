// Where a study's runs execute (schemas/tune.md, "Executors"). One task is one (trial, seed
// index) run: the subprocess `acas tune task --study S --trial T --seed K`, which trains,
// evaluates and writes its result file atomically. The driver alone writes the study file; an
// executor only starts tasks and says when they ended. Whether a task succeeded is decided by
// its result file, so a task that dies after writing it still counts, and one that exits 0
// without it does not.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "offline/tune/study_config.h"

namespace acas::offline::tune {

struct TaskId {
  std::int64_t trial = 0;
  int seed_index = 0;
  auto operator<=>(const TaskId&) const = default;
};

struct TaskEnded {
  TaskId task;
  std::string how;  // "exit 0", "killed by signal 9", "TIMEOUT", ...
};

// The command line of a task: program tune task --study S --trial T --seed K.
std::vector<std::string> task_command(const std::string& program,
                                      const std::filesystem::path& study, const TaskId& task);

class Executor {
 public:
  virtual ~Executor() = default;
  // Starts (or queues) the runs `seed_indices` of `trial`; returns each one's job handle, which
  // the study file keeps so that a resumed driver can adopt() a task still running.
  virtual std::vector<std::string> submit(std::int64_t trial,
                                          const std::vector<int>& seed_indices) = 0;
  // True when the task a killed driver left under `job` still runs here and will be reported.
  virtual bool adopt(const TaskId& task, const std::string& job) = 0;
  // Blocks until at least one task ended; empty only when none is in flight.
  virtual std::vector<TaskEnded> wait() = 0;
  virtual std::size_t in_flight() const = 0;
};

// `program` is the acas binary the tasks run (the driver's own, /proc/self/exe).
std::unique_ptr<Executor> make_executor(const ExecutorConfig& config, const std::string& program,
                                        const std::filesystem::path& study);

// Local: up to `processes` tasks at once as child processes (fork/exec, waitpid), the rest
// queued. Children die with the driver (PR_SET_PDEATHSIG), so a killed study leaves no
// orphan training into a directory the resumed study will use; adopt() is always false here.
std::unique_ptr<Executor> make_local_executor(unsigned processes, const std::string& program,
                                              const std::filesystem::path& study);

// Slurm: one sbatch job array per submission (one array task per seed index), a self-contained
// job script beside the runs, squeue for what is still queued or running, sacct (when the
// cluster keeps accounting) for how the others ended. Throws std::runtime_error at once if
// sbatch is not on PATH.
std::unique_ptr<Executor> make_slurm_executor(const SlurmOptions& options, unsigned cpus_per_task,
                                              const std::string& program,
                                              const std::filesystem::path& study);

// The pieces of the Slurm executor that need no cluster, for its unit tests.
std::string slurm_job_script(const SlurmOptions& options, unsigned cpus_per_task,
                             const std::string& program, const std::filesystem::path& study,
                             std::int64_t trial, const std::filesystem::path& log_dir);
// "JOBID" from `sbatch --parsable` output ("12345" or "12345;cluster"); throws on anything else.
std::string parse_sbatch_job_id(const std::string& output);
struct SlurmTaskState {
  std::string job;    // "12345_2"
  std::string state;  // "RUNNING", "COMPLETED", "FAILED", "TIMEOUT", "CANCELLED", ...
};
// Lines "JOBID|STATE|..." of `squeue -h -r -o %i|%T` or `sacct -n -P -X -o JobID,State`;
// "CANCELLED by 0" is read as CANCELLED; blank lines and job steps ("12345_2.batch") are skipped.
std::vector<SlurmTaskState> parse_slurm_states(const std::string& output);
// True for the states in which a task will not run again by itself.
bool slurm_state_is_final(const std::string& state);

std::string shell_quote(const std::string& word);

}  // namespace acas::offline::tune
