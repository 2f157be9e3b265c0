// Isolated episodes for `regress` and `sweep`: each episode is its own `roverloop run` child
// process, so that a crash, a hang or a memory blow-up is that episode's outcome, not the
// batch's. One place builds the child's command line and reads back what it left.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/scenario.h"
#include "tools/subprocess.h"

namespace roverloop {

struct EpisodeSpec {
  std::string scenario;               // scenario file
  std::vector<std::string> set;       // --set overrides, in order (the seed among them)
  std::filesystem::path dir;          // the episode's folder (created)
  bool score = false;                 // run --score (the perception scorecard)
  bool video = false;                 // write overlay.mp4
  double timeout_s = 0;               // wall-time limit (0 = none)
  double memory_limit_mb = 0;         // address-space limit (0 = none)
  std::filesystem::path bake_cache;   // run --bake-cache (empty = none)
  std::vector<std::string> launcher;  // a command the child runs under (`nice -n 10`,
                                      // `taskset -c 1`, a wrapper script); empty = none
};

// `--launcher` text split at white space; a launcher that names no program is an InputError.
std::vector<std::string> parse_launcher(const std::string& text);

// The child job for one episode (colour-only, quiet, a video only when asked): the launcher's
// words, then `roverloop run SCENARIO -q --out DIR` and the overrides.
Job episode_job(const EpisodeSpec& e);

// The number of episodes to run at once: `requested` when > 0, else one per core. Children
// render on their own thread (LP_NUM_THREADS=0, unless the user set it): with one episode per
// core that is llvmpipe's fastest.
int episode_parallelism(int requested);
constexpr int kMaxJobs = 4096;  // the most episodes at once that -j accepts (0: one per core)

// Readies this process to fork episodes of these scenarios (after episode_parallelism): reads
// their meshes, and, when the episodes will be forks of it (no launcher), makes the first
// scenario's GL context and compiles its programs (sim::Renderer::prepare), so that no episode
// does either again.
void prepare_episodes(const std::vector<sim::Scenario>& scenarios,
                      const std::vector<std::string>& launcher);

// What an episode left: {"outcome", "cause"} and, when it finished, "metrics", "end_time_s" and
// the scorecard's headline figures under "score". Outcomes beyond a run's own: "hang" (wall-time
// limit), "crash" (a signal), "out_of_memory" and "error" (a non-zero exit, with the tail of its
// stderr).
nlohmann::json episode_record(const EpisodeSpec& e, const ProcessResult& r);

}  // namespace roverloop
