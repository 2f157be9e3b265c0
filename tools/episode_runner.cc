#include "tools/episode_runner.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "config/fields.h"
#include "sim/process.h"
#include "sim/renderer.h"
#include "sim/world.h"
#include "tools/input_error.h"
#include "tools/media.h"

namespace roverloop {
namespace fs = std::filesystem;

Job episode_job(const EpisodeSpec& e) {
  std::error_code ec;
  fs::create_directories(e.dir, ec);
  Job j;
  j.argv = e.launcher;
  j.argv.insert(j.argv.end(), {self_path(), "run", e.scenario, "-q", "--out", e.dir.string()});
  if (!e.video) j.argv.push_back("--no-video");
  if (e.score) j.argv.push_back("--score");
  // a batch shares baked light through its own folder or not at all (not the user's cache)
  if (e.bake_cache.empty())
    j.argv.push_back("--no-bake-cache");
  else
    j.argv.insert(j.argv.end(), {"--bake-cache", e.bake_cache.string()});
  for (const std::string& s : e.set) j.argv.insert(j.argv.end(), {"--set", s});
  if (e.launcher.empty()) j.in_process = self_main();  // a launcher is a program to exec
  j.stdout_path = (e.dir / "stdout.txt").string();
  j.stderr_path = (e.dir / "stderr.txt").string();
  j.timeout_s = e.timeout_s;
  j.memory_limit_mb = e.memory_limit_mb;
  return j;
}

std::vector<std::string> parse_launcher(const std::string& text) {
  std::vector<std::string> words;
  std::istringstream in(text);
  for (std::string w; in >> w;) words.push_back(w);
  if (!text.empty() && words.empty())
    throw InputError("--launcher '" + text + "': names no program (e.g. --launcher 'nice -n 10')");
  return words;
}

int episode_parallelism(int requested) {
  setenv("LP_NUM_THREADS", "0", 0);
  return requested > 0 ? requested
                       : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void prepare_episodes(const std::vector<sim::Scenario>& scenarios,
                      const std::vector<std::string>& launcher) {
  for (const sim::Scenario& s : scenarios) sim::preload_meshes(s);
  if (scenarios.empty() || !launcher.empty() || !self_main()) return;
  bool prepared = false;
  try {
    media::preload();  // an episode that writes a video finds its encoders loaded
    prepared = sim::Renderer::prepare(scenarios.front().camera);
  } catch (const std::exception&) {  // no OSMesa or no module: each episode says so
    return;
  }
  if (!prepared && !sim::single_threaded_process())
    std::fprintf(stderr,
                 "roverloop: the GL context made before forking left a thread running: each "
                 "episode is exec'd instead (slower by about 0.2 s)\n");
}

nlohmann::json episode_record(const EpisodeSpec& e, const ProcessResult& pr) {
  nlohmann::json rec;
  auto tail = [&] {
    std::ifstream in(e.dir / "stderr.txt");
    std::string t((std::istreambuf_iterator<char>(in)), {});
    return t.size() > 2000 ? t.substr(t.size() - 2000) : t;
  };
  if (pr.timed_out) {
    rec["outcome"] = "hang";
    rec["cause"] =
        "no result within the wall-time limit of " + config::number_text(e.timeout_s, 6) + " s";
  } else if (pr.signal) {
    rec["outcome"] = "crash";
    rec["cause"] = "killed by signal " + std::to_string(pr.signal);
    rec["stderr"] = tail();
  } else if (pr.exit_code != 0) {
    const std::string err = tail();
    // std::bad_alloc, or OpenCV's allocator refusing
    const bool oom = err.find("bad_alloc") != std::string::npos ||
                     err.find("Insufficient memory") != std::string::npos;
    rec["outcome"] = oom ? "out_of_memory" : "error";
    rec["cause"] = oom ? "ran out of memory (limit " + std::to_string(e.memory_limit_mb) + " MB)"
                       : "exit code " + std::to_string(pr.exit_code);
    rec["stderr"] = err;
  } else {
    try {
      std::ifstream in(e.dir / "summary.json");
      const nlohmann::json s = nlohmann::json::parse(in);
      rec["outcome"] = s.at("outcome");
      rec["cause"] = s.at("cause");
      rec["metrics"] = s.at("metrics");
      rec["end_time_s"] = s.at("end_time_s");
      if (s.contains("score")) {  // the headline figures; the rest stays in summary.json
        const nlohmann::json& sc = s["score"];
        rec["score"] = {{"false_alarms", sc["false_alarms"]},
                        {"alarms", sc["alarms"]},
                        {"missed_hazards", sc["missed_hazards"]},
                        {"flow_over_3px", sc["flow"]["over_3px"]},
                        {"flow_median_px", sc["flow"]["median_px"]},
                        {"foe_median_error_px", sc["foe"]["median_error_px"]}};
      }
    } catch (const std::exception& ex) {
      rec["outcome"] = "error";
      rec["cause"] = std::string("unreadable summary.json: ") + ex.what();
    }
  }
  return rec;
}

}  // namespace roverloop
