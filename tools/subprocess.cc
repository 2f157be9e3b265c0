#include "tools/subprocess.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <stdexcept>
#include <thread>

#include "sim/process.h"

namespace roverloop {

std::string self_path() { return std::filesystem::read_symlink("/proc/self/exe").string(); }

namespace {

MainFunction g_self_main = nullptr;  // set once by the executable's main, before any job

using Clock = std::chrono::steady_clock;

pid_t start(const Job& j) {
  std::vector<char*> argv;
  for (const std::string& a : j.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const bool in_process = j.in_process && sim::single_threaded_process();
  // what this process buffered would otherwise be written again by the child
  std::fflush(nullptr);
  std::cout.flush();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed: cannot start a child process");
  if (pid == 0) {  // child: redirect, then run or exec; before exec only async-signal-safe calls
    // dies with the batch: a killed sweep or regress leaves no episode running on (and if the
    // parent died before this line, the child is already an orphan: it ends at once)
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    auto redirect = [](const std::string& path, int fd) {
      if (path.empty()) return;
      const int f = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (f >= 0) dup2(f, fd), close(f);
    };
    redirect(j.stdout_path, STDOUT_FILENO);
    redirect(j.stderr_path, STDERR_FILENO);
    setpgid(0, 0);  // its own group, so a timeout kills what it started too
    if (j.memory_limit_mb > 0) {
      const rlim_t bytes = static_cast<rlim_t>(j.memory_limit_mb * 1024 * 1024);
      const struct rlimit lim = {bytes, bytes};
      setrlimit(RLIMIT_AS, &lim);
    }
    if (in_process) {  // a single-threaded parent: the fork may run anything
      const int status = j.in_process(static_cast<int>(argv.size()) - 1, argv.data());
      // the streams flushed and the at_quick_exit handlers run, but not the static destructors
      // of the process's libraries (LLVM's, Mesa's: a tenth of a short episode's process)
      std::cout.flush();
      std::cerr.flush();
      std::fflush(nullptr);
      std::quick_exit(status);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  setpgid(pid, pid);  // also from the parent: no window in which a kill would miss it
  return pid;
}

// A file descriptor that becomes readable when the process ends, or -1 where the kernel has
// none (before Linux 5.3). Called directly: Debian 12's <sys/pidfd.h> declares it without C
// linkage for C++.
int pidfd_of(pid_t pid) { return static_cast<int>(syscall(SYS_pidfd_open, pid, 0)); }

// Waits until one of the running children may have ended or `seconds` passed: on the
// children's pidfds where the kernel has them, so that an ended episode is collected at once;
// else by sleeping a poll interval.
void wait_for_children(const std::vector<int>& pidfds, double seconds) {
  constexpr double kPollIntervalS = 0.01;  // without pidfds: how late an ended child is seen
  const bool all =
      !pidfds.empty() && std::none_of(pidfds.begin(), pidfds.end(), [](int fd) { return fd < 0; });
  if (!all) {
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(seconds, kPollIntervalS)));
    return;
  }
  std::vector<pollfd> fds;
  for (const int fd : pidfds) fds.push_back({fd, POLLIN, 0});
  const int ms = static_cast<int>(std::max(1.0, std::ceil(seconds * 1000.0)));
  poll(fds.data(), fds.size(), ms);
}

}  // namespace

void set_self_main(MainFunction m) { g_self_main = m; }
MainFunction self_main() { return g_self_main; }

void run_jobs(const std::vector<Job>& jobs, int parallel,
              const std::function<void(size_t, const ProcessResult&)>& done) {
  struct Running {
    size_t index;
    Clock::time_point started;
    int pidfd;
  };
  std::map<pid_t, Running> running;
  size_t next = 0;
  parallel = std::max(1, parallel);
  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && static_cast<int>(running.size()) < parallel) {
      const pid_t pid = start(jobs[next]);
      running[pid] = {next, Clock::now(), pidfd_of(pid)};
      ++next;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0 && running.count(pid)) {
      const Running r = running[pid];
      running.erase(pid);
      if (r.pidfd >= 0) close(r.pidfd);
      ProcessResult res;
      res.wall_s = std::chrono::duration<double>(Clock::now() - r.started).count();
      if (WIFEXITED(status)) res.exit_code = WEXITSTATUS(status);
      if (WIFSIGNALED(status)) res.signal = WTERMSIG(status);
      const double limit = jobs[r.index].timeout_s;
      res.timed_out = limit > 0 && res.signal == SIGKILL && res.wall_s >= limit;
      done(r.index, res);
      continue;
    }
    // time limits: kill the child's whole process group; wait no longer than the nearest one
    constexpr double kMaxWaitS = 1.0;  // and no longer than this, limits or not
    double until_limit = kMaxWaitS;
    std::vector<int> pidfds;
    for (const auto& [p, r] : running) {
      pidfds.push_back(r.pidfd);
      const double limit = jobs[r.index].timeout_s;
      if (limit <= 0) continue;
      const double left = limit - std::chrono::duration<double>(Clock::now() - r.started).count();
      if (left < 0)
        kill(-p, SIGKILL);
      else
        until_limit = std::min(until_limit, left);
    }
    wait_for_children(pidfds, until_limit);
  }
}

}  // namespace roverloop
