#include "tools/run_status.h"

#include <signal.h>

#include <nlohmann/json.hpp>
// GCC 12 warns of an uninitialised std::function inside <regex> when it inlines the regex
// compiler with -O2 and the sanitizers (a false positive in the library's own code)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <regex>

#include "tools/input_error.h"
#include "tools/output_file.h"

namespace roverloop {
namespace fs = std::filesystem;

namespace {

volatile sig_atomic_t g_stop_signal = 0;

void on_stop(int sig) { g_stop_signal = sig; }

}  // namespace

void install_stop_handlers() {
  struct sigaction sa = {};
  sa.sa_handler = on_stop;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND | SA_RESTART;  // the second signal has its default effect
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int stop_signal() { return g_stop_signal; }

const char* signal_name(int sig) {
  switch (sig) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "a signal";
  }
}

void mark_failed(const std::string& path, const std::string& what) {
  try {
    write_file(path, nlohmann::json({{"status", kStatusFailed}, {"error", what}}).dump(2) + "\n");
  } catch (const std::exception&) {  // the error being reported is the one that counts
  }
}

void refuse_other_outputs(const fs::path& dir, const std::string& command,
                          std::initializer_list<OtherOutput> others) {
  std::error_code ec;
  for (const OtherOutput& o : others)
    if (fs::exists(dir / o.marker, ec))
      throw InputError(dir.string() + ": holds " + o.what + " (" + o.marker + "), which " +
                       command + "'s files would mix with; choose another output folder");
}

int remove_earlier_outputs(const fs::path& dir, const std::vector<std::string>& names,
                           const std::string& folder_pattern) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  int removed = 0;
  // a symbolic link is someone's choice of where that output goes: kept, and written through
  auto remove = [&](const fs::path& p) {
    if (!fs::is_symlink(fs::symlink_status(p, ec))) removed += fs::remove_all(p, ec) > 0 ? 1 : 0;
  };
  for (const std::string& n : names) remove(dir / n);
  const std::regex folders(folder_pattern.empty() ? "$^" : folder_pattern);
  static const std::regex temporary(R"(\..+\.(tmp|export)-[0-9-]+)");  // tools/output_file.cc
  std::vector<fs::path> stale;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if ((e.is_directory() && std::regex_match(name, folders)) || std::regex_match(name, temporary))
      stale.push_back(e.path());
  }
  for (const fs::path& p : stale) remove(p);
  return removed;
}

}  // namespace roverloop
