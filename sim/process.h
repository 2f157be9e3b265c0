// The calling process's threads. A fork of a process with other threads holds only the forking
// one, and any lock another held stays locked: only a single-threaded process may fork and then
// run more than exec (the batches' forked episodes, the renderer's prepared context).
#pragma once

#include <filesystem>
#include <system_error>

namespace roverloop::sim {

// Whether this process has one thread (/proc/self/task).
inline bool single_threaded_process() {
  std::error_code ec;
  int n = 0;
  for (auto it = std::filesystem::directory_iterator("/proc/self/task", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec))
    ++n;
  return !ec && n == 1;
}

}  // namespace roverloop::sim
