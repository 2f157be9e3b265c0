// Runs the roverloop binary with arguments (stderr merged into the output), for the CLI tests.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>

namespace roverloop::testing_cli {

// (exit status, stdout + stderr); status -1 when it did not exit normally.
inline std::pair<int, std::string> run(const std::string& args) {
  std::string out;
  FILE* p = popen((std::string(ROVERLOOP_BINARY) + " " + args + " 2>&1").c_str(), "r");
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

// The same under coreutils' `timeout`: a run that has not ended after `seconds` is killed and
// its status is 124, so a hang fails the test instead of stalling it.
inline std::pair<int, std::string> run_within(int seconds, const std::string& args) {
  std::string out;
  FILE* p = popen(("timeout -k 5 " + std::to_string(seconds) + " " + std::string(ROVERLOOP_BINARY) +
                   " " + args + " 2>&1")
                      .c_str(),
                  "r");
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

// A file's bytes (empty when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

}  // namespace roverloop::testing_cli
