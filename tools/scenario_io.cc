#include "tools/scenario_io.h"

#include "sim/scenario_file.h"
#include "sim/world.h"
#include "tools/input_error.h"

namespace roverloop {

sim::WorldScenario load_world_scenario(const std::string& path,
                                       const std::vector<std::string>& set) {
  try {
    const YAML::Node root = sim::load_layered(path, set);
    sim::WorldScenario s = sim::read_scenario<sim::WorldScenario>(root, path);
    sim::check(s);
    return s;
  } catch (const sim::ScenarioError& e) {
    throw InputError(e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError(path + ": " + e.what());
  }
}

}  // namespace roverloop
