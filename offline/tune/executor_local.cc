// The local executor: child processes of the driver, at most `processes` at once.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <map>
#include <stdexcept>

#include "offline/tune/executor.h"
#include "offline/tune/study_task.h"

namespace acas::offline::tune {

namespace {

std::string describe_status(int status) {
  if (WIFEXITED(status)) {
    return "exit " + std::to_string(WEXITSTATUS(status));
  }
  if (WIFSIGNALED(status)) {
    return "killed by signal " + std::to_string(WTERMSIG(status));
  }
  return "status " + std::to_string(status);
}

class LocalExecutor final : public Executor {
 public:
  LocalExecutor(unsigned processes, std::string program, std::filesystem::path study)
      : processes_(processes), program_(std::move(program)), study_(std::move(study)) {}

  ~LocalExecutor() override {
    // The driver is going away (an error): its tasks go with it, as on a kill.
    for (const auto& [pid, task] : running_) {
      ::kill(pid, SIGTERM);
      int status = 0;
      ::waitpid(pid, &status, 0);
    }
  }

  std::vector<std::string> submit(std::int64_t trial, const std::vector<int>& seeds) override {
    for (const int k : seeds) {
      queued_.push_back({trial, k});
    }
    start_queued();
    return std::vector<std::string>(seeds.size(), "local");
  }

  bool adopt(const TaskId&, const std::string&) override { return false; }

  std::vector<TaskEnded> wait() override {
    std::vector<TaskEnded> ended;
    if (running_.empty()) {
      return ended;
    }
    int status = 0;
    pid_t pid = -1;
    do {
      pid = ::waitpid(-1, &status, 0);
    } while (pid < 0 && errno == EINTR);
    if (pid < 0) {
      throw std::runtime_error(std::string("local executor: waitpid: ") + std::strerror(errno));
    }
    const auto it = running_.find(pid);
    if (it != running_.end()) {
      ended.push_back({it->second, describe_status(status)});
      running_.erase(it);
    }
    start_queued();
    return ended;
  }

  std::size_t in_flight() const override { return running_.size() + queued_.size(); }

 private:
  void start_queued() {
    while (running_.size() < processes_ && !queued_.empty()) {
      const TaskId task = queued_.front();
      queued_.pop_front();
      running_[spawn(task)] = task;
    }
  }

  pid_t spawn(const TaskId& task) {
    const std::vector<std::string> command = task_command(program_, study_, task);
    const std::filesystem::path out = run_directory(study_, task) / "task.out";
    std::vector<char*> argv;
    for (const std::string& word : command) {
      argv.push_back(const_cast<char*>(word.c_str()));
    }
    argv.push_back(nullptr);
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
      throw std::runtime_error(std::string("local executor: fork: ") + std::strerror(errno));
    }
    if (pid == 0) {
      // Only async-signal-safe calls from here to exec.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) {
        ::_exit(127);  // the driver died before the line above took effect
      }
      const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
      if (fd >= 0) {
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
      }
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    return pid;
  }

  unsigned processes_;
  std::string program_;
  std::filesystem::path study_;
  std::deque<TaskId> queued_;
  std::map<pid_t, TaskId> running_;
};

}  // namespace

std::unique_ptr<Executor> make_local_executor(unsigned processes, const std::string& program,
                                              const std::filesystem::path& study) {
  return std::make_unique<LocalExecutor>(processes, program, study);
}

}  // namespace acas::offline::tune
