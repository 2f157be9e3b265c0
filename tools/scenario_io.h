// Loading scenario files for the subcommands: every problem becomes an InputError.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "sim/scenario.h"

namespace roverloop {

// Defaults, then the file, then the --set overrides; checked. With `episode`, the goal and the
// expectation must be complete too (what `run` needs); `world` and `render` need only the world.
sim::Scenario load_scenario(const std::string& path, const std::vector<std::string>& set,
                            bool episode);

// A stable hash (FNV-1a, 16 hex digits) of a text, and of the fully resolved scenario (for
// summaries, sweep identities and metadata).
std::string hash_hex(std::string_view text);
std::string scenario_hash(const sim::Scenario& s);

}  // namespace roverloop
