// The Slurm executor: sbatch job arrays, squeue and sacct.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "offline/common/atomic_file.h"
#include "offline/tune/executor.h"
#include "offline/tune/study_task.h"

namespace acas::offline::tune {

namespace {

struct Captured {
  int status = -1;
  std::string output;  // stdout and stderr
};

Captured capture(const std::vector<std::string>& command) {
  std::string line;
  for (const std::string& word : command) {
    line += shell_quote(word) + " ";
  }
  line += "2>&1";
  Captured c;
  FILE* pipe = ::popen(line.c_str(), "r");
  if (pipe == nullptr) {
    throw std::runtime_error("slurm executor: cannot run " + command.front());
  }
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) {
    c.output.append(buffer, n);
  }
  c.status = ::pclose(pipe);
  return c;
}

bool succeeded(const Captured& c) {
  return WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0;
}

std::string first_line(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (!dir.empty() && ::access((dir + "/" + program).c_str(), X_OK) == 0) {
      return true;
    }
  }
  return false;
}

class SlurmExecutor final : public Executor {
 public:
  SlurmExecutor(SlurmOptions options, unsigned cpus, std::string program,
                std::filesystem::path study)
      : options_(std::move(options)),
        cpus_(cpus),
        program_(std::move(program)),
        study_(std::filesystem::absolute(study)) {
    for (const char* tool : {"sbatch", "squeue"}) {
      if (!on_path(tool)) {
        throw std::runtime_error(
            std::string("slurm executor: ") + tool +
            " not found on PATH (Slurm not installed, or not a submit host); run where Slurm "
            "is reachable, or set \"executor\": {\"kind\": \"local\"}; the study is unchanged");
      }
    }
  }

  std::vector<std::string> submit(std::int64_t trial, const std::vector<int>& seeds) override {
    const std::filesystem::path trial_dir = run_directory(study_, {trial, 0}).parent_path();
    std::filesystem::create_directories(trial_dir);
    const std::filesystem::path script = trial_dir / "job.sh";
    write_file_atomically(
        script, slurm_job_script(options_, cpus_, program_, study_, trial, trial_dir), 0755);
    std::string array;
    for (const int k : seeds) {
      array += (array.empty() ? "" : ",") + std::to_string(k);
    }
    const Captured c = capture({"sbatch", "--parsable", "--array=" + array, script.string()});
    if (!succeeded(c)) {
      throw std::runtime_error("slurm executor: sbatch failed for trial " + std::to_string(trial) +
                               ": " + first_line(c.output) +
                               "; is slurmctld reachable (`sinfo`)? The study is unchanged: "
                               "`acas tune resume` submits it again");
    }
    const std::string job = parse_sbatch_job_id(c.output);
    std::vector<std::string> handles;
    for (const int k : seeds) {
      const std::string handle = job + "_" + std::to_string(k);
      tracked_[handle] = {trial, k};
      handles.push_back(handle);
    }
    return handles;
  }

  bool adopt(const TaskId& task, const std::string& job) override {
    if (job.empty() || job == "local") {
      return false;
    }
    tracked_[job] = task;
    return true;  // the next poll says whether it still runs or how it ended
  }

  std::vector<TaskEnded> wait() override {
    std::vector<TaskEnded> ended;
    bool first = true;
    while (!tracked_.empty() && ended.empty()) {
      if (!first) {
        std::this_thread::sleep_for(std::chrono::duration<double>(options_.poll_seconds));
      }
      first = false;
      ended = poll();
    }
    return ended;
  }

  std::size_t in_flight() const override { return tracked_.size(); }

 private:
  std::string job_list() const {
    std::set<std::string> jobs;
    for (const auto& [handle, task] : tracked_) {
      jobs.insert(handle.substr(0, handle.find('_')));
    }
    std::string list;
    for (const std::string& j : jobs) {
      list += (list.empty() ? "" : ",") + j;
    }
    return list;
  }

  std::vector<TaskEnded> poll() {
    const std::string jobs = job_list();
    const Captured queue = capture({"squeue", "-h", "-r", "-o", "%i|%T", "-j", jobs});
    std::map<std::string, std::string> states;
    if (succeeded(queue)) {
      for (const SlurmTaskState& s : parse_slurm_states(queue.output)) {
        states[s.job] = s.state;
      }
    } else if (queue.output.find("Invalid job id") == std::string::npos) {
      // squeue refuses ids it has forgotten; anything else means the controller is unreachable.
      throw std::runtime_error("slurm executor: squeue failed: " + first_line(queue.output) +
                               "; the study is unchanged: `acas tune resume` continues it");
    }
    // sacct knows how finished tasks ended where the cluster keeps accounting; without it the
    // result file alone decides.
    if (on_path("sacct")) {
      const Captured accounting =
          capture({"sacct", "-n", "-P", "-X", "-o", "JobID,State", "-j", jobs});
      if (succeeded(accounting)) {
        for (const SlurmTaskState& s : parse_slurm_states(accounting.output)) {
          if (!states.contains(s.job) || slurm_state_is_final(s.state)) {
            states[s.job] = s.state;
          }
        }
      }
    }
    std::vector<TaskEnded> ended;
    for (auto it = tracked_.begin(); it != tracked_.end();) {
      const auto state = states.find(it->first);
      const bool queued = state != states.end() && !slurm_state_is_final(state->second);
      if (queued) {
        ++it;
        continue;
      }
      ended.push_back({it->second, state != states.end() ? state->second : "left the queue"});
      it = tracked_.erase(it);
    }
    return ended;
  }

  SlurmOptions options_;
  unsigned cpus_;
  std::string program_;
  std::filesystem::path study_;
  std::map<std::string, TaskId> tracked_;  // array task handle -> run
};

}  // namespace

std::string shell_quote(const std::string& word) {
  std::string quoted = "'";
  for (const char c : word) {
    quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  }
  return quoted + "'";
}

std::string slurm_job_script(const SlurmOptions& options, unsigned cpus_per_task,
                             const std::string& program, const std::filesystem::path& study,
                             std::int64_t trial, const std::filesystem::path& log_dir) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# acas tune: trial " << trial << " of " << study.string()
    << "; one array task per training seed index.\n"
    << "#SBATCH --job-name=acas-tune-" << trial << "\n"
    << "#SBATCH --cpus-per-task=" << cpus_per_task << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --time=" << options.time_limit << "\n"
    << "#SBATCH --output=" << (log_dir / "slurm-%A_%a.out").string() << "\n";
  if (!options.partition.empty()) {
    s << "#SBATCH --partition=" << options.partition << "\n";
  }
  if (!options.memory.empty()) {
    s << "#SBATCH --mem=" << options.memory << "\n";
  }
  for (const std::string& extra : options.extra_args) {
    s << "#SBATCH " << extra << "\n";
  }
  std::vector<std::string> command = task_command(program, study, {trial, 0});
  command.pop_back();  // the seed index comes from the array task
  s << "set -euo pipefail\n"
    << "export OMP_NUM_THREADS=" << cpus_per_task << "\n"
    << "exec";
  for (const std::string& word : command) {
    s << " " << shell_quote(word);
  }
  s << " \"${SLURM_ARRAY_TASK_ID}\"\n";
  return s.str();
}

std::string parse_sbatch_job_id(const std::string& output) {
  const std::string line = first_line(output);
  const std::string id = line.substr(0, line.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error("slurm executor: unexpected sbatch output '" + line + "'");
  }
  return id;
}

std::vector<SlurmTaskState> parse_slurm_states(const std::string& output) {
  std::vector<SlurmTaskState> states;
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    const std::size_t bar = line.find('|');
    if (bar == std::string::npos || bar == 0) {
      continue;
    }
    SlurmTaskState s;
    s.job = line.substr(0, bar);
    if (s.job.find('.') != std::string::npos) {
      continue;
    }
    std::string state = line.substr(bar + 1);
    state = state.substr(0, state.find('|'));
    s.state = state.substr(0, state.find(' '));
    states.push_back(std::move(s));
  }
  return states;
}

bool slurm_state_is_final(const std::string& state) {
  static const std::set<std::string> kFinal = {
      "COMPLETED", "FAILED",   "TIMEOUT",   "CANCELLED", "NODE_FAIL",   "OUT_OF_MEMORY",
      "BOOT_FAIL", "DEADLINE", "PREEMPTED", "REVOKED",   "SPECIAL_EXIT"};
  return kFinal.contains(state);
}

std::unique_ptr<Executor> make_slurm_executor(const SlurmOptions& options, unsigned cpus_per_task,
                                              const std::string& program,
                                              const std::filesystem::path& study) {
  return std::make_unique<SlurmExecutor>(options, cpus_per_task, program, study);
}

}  // namespace acas::offline::tune
