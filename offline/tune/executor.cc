#include "offline/tune/executor.h"

#include <string>

namespace acas::offline::tune {

std::vector<std::string> task_command(const std::string& program,
                                      const std::filesystem::path& study, const TaskId& task) {
  return {program,
          "tune",
          "task",
          "--study",
          std::filesystem::absolute(study).string(),
          "--trial",
          std::to_string(task.trial),
          "--seed",
          std::to_string(task.seed_index)};
}

std::unique_ptr<Executor> make_executor(const ExecutorConfig& config, const std::string& program,
                                        const std::filesystem::path& study) {
  if (config.kind == ExecutorKind::kSlurm) {
    return make_slurm_executor(config.slurm, config.threads_per_task, program, study);
  }
  return make_local_executor(config.processes, program, study);
}

}  // namespace acas::offline::tune
