// The closed loop: physics, camera and navigator in one episode with one owner of time, an
// integer physics tick. The camera renders on its ticks (every rate_hz / fps), the navigator
// steps on each delivered frame, its command reaches the tracks nav_latency_s later and is held
// until the next one (zero-order hold); the track controller runs every tick. The episode ends
// with an outcome and its cause; it never throws for what happens in the world.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <vector>

#include "nav/navigator.h"
#include "sim/renderer.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace roverloop::sim {

struct TrajectoryRow {  // one per camera frame
  int64_t frame = 0;
  double t_s = 0;
  double x_m = 0, y_m = 0, z_m = 0, yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
  double speed_mps = 0;
  double cmd_forward = 0, cmd_turn = 0;          // the decision of this frame
  double belt_left_mps = 0, belt_right_mps = 0;  // the set-points applied now
  nav::Behaviour behaviour = nav::Behaviour::kCruise;
};

struct Metrics {
  double distance_m = 0;  // path length driven (xy)
  double path_ratio = 0;  // path length over the straight start-to-end distance
  double duration_s = 0;
  double speed_m_per_h = 0;    // average, as rover teams quote it
  double min_clearance_m = 0;  // smallest gap between the footprint and a hazard rock's edge
                               // (sampled per frame, 0 on collision; -1: no hazard rock)
  int avoidance_manoeuvres = 0;
  int64_t frames = 0;
};

struct Timing {  // wall-clock; not part of the deterministic result
  double wall_s = 0, physics_s = 0, render_s = 0, nav_s = 0;
  double realtime_factor = 0;
  double nav_ms_per_frame = 0;
};

struct EpisodeResult {
  std::string outcome;  // one of kOutcomes
  std::string cause;    // in words
  double end_time_s = 0;
  int collision_rock = 0;  // rock id for collisions
  Metrics metrics;
  Timing timing;
  std::vector<TrajectoryRow> trajectory;
  std::string gl_info;
};

// What observers see after each frame: read-only views of the loop's state.
struct FrameView {
  const World& world;
  const CameraImage& image;
  const nav::Decision& decision;
  const Eigen::Isometry3d& X_WC;
  const TrajectoryRow& row;
  const Intrinsics& K;
};
// Returns false to end the episode after this frame (outcome timeout, e.g. a recording's length).
using FrameObserver = std::function<bool(const FrameView&)>;

// Runs one episode. Throws std::invalid_argument for a scenario that check(s, true) rejects and
// std::runtime_error when the renderer cannot start; everything else is an outcome. Observers
// see depth and instance ids only with outputs = kGroundTruth (the navigator needs neither).
EpisodeResult run_episode(const Scenario& s, const FrameObserver& observer = {},
                          const std::function<void(double t_s)>& progress = {},
                          Renderer::Outputs outputs = Renderer::Outputs::kColour);

// Gap between the rover's footprint (an oriented rectangle in xy) and a rock's circle; <= 0 when
// they overlap. X_BW: world to rover body (the inverse of the rover's pose).
double footprint_gap(const Eigen::Isometry3d& X_BW, const RoverParams& r, const Rock& rock);

}  // namespace roverloop::sim
