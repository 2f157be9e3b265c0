// Child processes for isolated episodes: `regress` and `sweep` run each episode as its own
// `roverloop run` process, so that a crash or a hang is that episode's outcome, not the batch's.
// The `roverloop` executable forks its episodes without exec (its libraries are then loaded once,
// by the batch, instead of once per episode: docs/benchmarks.md); other callers exec.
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

// An executable's entry point, run in a fork of the calling process.
using MainFunction = int (*)(int argc, char** argv);

struct Job {
  std::vector<std::string> argv;  // argv[0] is the program path
  // When set, and the parent has a single thread, the child runs in_process(argv) in the fork
  // and exits with its status, with no exec (argv[0] must then be this executable); otherwise,
  // or from a parent with several threads, it execs argv.
  MainFunction in_process = nullptr;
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

// This executable's own main, when it registered one (the `roverloop` executable does, unless
// ROVERLOOP_EPISODE_EXEC=1 asks for an exec per episode); nullptr otherwise.
void set_self_main(MainFunction m);
MainFunction self_main();

}  // namespace roverloop
