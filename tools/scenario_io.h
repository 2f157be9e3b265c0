// Loading scenario files for the subcommands: every problem becomes an InputError.
#pragma once

#include <string>
#include <vector>

#include "sim/scenario.h"

namespace roverloop {

// Defaults, then the file, then the --set overrides; checked. With `episode`, the goal and the
// expectation must be complete too (what `run` needs); `world` and `render` need only the world.
sim::Scenario load_scenario(const std::string& path, const std::vector<std::string>& set,
                            bool episode);

// A stable hash (FNV-1a, hex) of the fully resolved scenario, for summaries and sweep ids.
std::string scenario_hash(const sim::Scenario& s);

}  // namespace roverloop
