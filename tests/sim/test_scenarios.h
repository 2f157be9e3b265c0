// Small scenarios shared by the sim tests.
#pragma once

#include "sim/world_params.h"

namespace roverloop::sim::testing_scenarios {

// Flat, rock-free ground 20 m x 20 m; the rover at (-5, 0) facing +x.
inline WorldScenario flat() {
  WorldScenario s;
  s.world.rocks.random = false;
  s.world.terrain.rms_slope_deg = 0.0;
  s.world.terrain.size_m = 20.0;
  s.rover.start.x_m = -5.0;
  return s;
}

}  // namespace roverloop::sim::testing_scenarios
