#include "tools/scenario_io.h"

#include <cstdio>

#include "sim/random.h"
#include "sim/scenario_file.h"
#include "tools/input_error.h"

namespace roverloop {

sim::Scenario load_scenario(const std::string& path, const std::vector<std::string>& set,
                            bool episode) {
  try {
    sim::Scenario s = sim::read_layered<sim::Scenario>(path, set);
    sim::check(s, episode);
    return s;
  } catch (const sim::ScenarioError& e) {
    throw InputError(e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError(path + ": " + e.what());
  }
}

std::string hash_hex(std::string_view text) {
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(sim::fnv1a(text)));
  return out;
}

std::string scenario_hash(const sim::Scenario& s) { return hash_hex(sim::dump_scenario(s)); }

}  // namespace roverloop
