// Loading scenario files for the subcommands: every problem becomes an InputError.
#pragma once

#include <string>
#include <vector>

#include "sim/world_params.h"

namespace roverloop {

sim::WorldScenario load_world_scenario(const std::string& path,
                                       const std::vector<std::string>& set);

}  // namespace roverloop
