// Child processes for isolated episodes: `regress` and `sweep` run each episode as its own
// `roverloop run` process, so that a crash or a hang is that episode's outcome, not the batch's.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace roverloop {

struct ProcessResult {
  int exit_code = -1;  // when it exited
  int signal = 0;      // when a signal ended it (SIGKILL after a timeout)
  bool timed_out = false;
  double wall_s = 0;
};

struct Job {
  std::vector<std::string> argv;  // argv[0] is the program path
  std::string stdout_path, stderr_path;
  double timeout_s = 0;        // 0 = none
  double memory_limit_mb = 0;  // address-space limit of the child (RLIMIT_AS); 0 = none
};

// Runs `jobs` with at most `parallel` at once; `done(i, result)` is called in the parent as each
// one ends (in completion order). Throws std::runtime_error when fork fails.
void run_jobs(const std::vector<Job>& jobs, int parallel,
              const std::function<void(size_t, const ProcessResult&)>& done);

// This executable's path (for re-running roverloop as a child).
std::string self_path();

}  // namespace roverloop
