// The closed loop: physics, camera and navigator in one episode with one owner of time, an
// integer physics tick. The camera renders on its ticks (every rate_hz / fps), the navigator
// steps on each delivered frame, its command reaches the tracks nav_latency_s later and is held
// until the next one (zero-order hold); the track controller runs every tick. The episode ends
// with an outcome and its cause; it never throws for what happens in the world.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <optional>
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
  bool light_cached = false;  // the camera loaded the sun's baked light (Renderer::use_bake_cache)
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

// A driver other than the built-in navigator (drive.mode = python): given the frame's sensors
// and image, the command for the tracks.
using Policy = std::function<nav::Command(const nav::Frame& sensors, const CameraImage& image)>;

// One episode, stepped a camera frame at a time: the constructor builds the world and the
// camera and captures the first frame; decide() takes the driver's decision for the current
// frame; advance() runs the physics ticks to the next frame and captures it. run_episode() is
// this loop with the built-in navigator; the Python API steps it from Python.
class Episode {
 public:
  // Throws std::invalid_argument for a scenario that check(s, true) rejects and
  // std::runtime_error when the renderer cannot start. With outputs = kGroundTruth every frame
  // carries depth and instance ids too.
  explicit Episode(const Scenario& s, Renderer::Outputs outputs = Renderer::Outputs::kColour);
  ~Episode();
  Episode(const Episode&) = delete;
  Episode& operator=(const Episode&) = delete;

  // The navigator's parameters in this loop: the scenario's, with the simulated camera's
  // intrinsics, height, tilt and lever arm.
  const nav::NavParams& nav_params() const { return nav_params_; }
  // The target goal's operator click: the target rock's top in the first frame.
  std::optional<cv::Point2f> target_click() const { return target_click_; }

  // The current frame: what a navigator gets (grey image, time, gyro, heading, odometry) and the
  // whole image (colour, and ground truth when asked for).
  const nav::Frame& sensors() const { return sensors_; }
  const CameraImage& image() const { return image_; }
  const Eigen::Isometry3d& X_WC() const { return X_WC_; }
  const World& world() const;
  const Intrinsics& intrinsics() const;
  int64_t frame() const { return frame_; }

  // The driver's decision for the current frame: logged in the trajectory and queued for the
  // tracks nav_latency_s later (ignored by the tracks when the scenario's script drives). Once
  // per frame, before advance() and view() (std::logic_error otherwise).
  const TrajectoryRow& decide(const nav::Decision& d);
  FrameView view(const nav::Decision& d) const;
  // Runs the physics to the next camera frame and captures it; false when the episode ended on
  // the way (outcome set) or had ended before.
  bool advance();
  // Ends the episode now with this outcome (an observer's stop).
  void end(const char* outcome, std::string cause);
  bool done() const { return !res_.outcome.empty(); }
  const std::string& outcome() const { return res_.outcome; }  // empty until done()
  const std::string& cause() const { return res_.cause; }
  // Time spent in the driver, for the timing figures.
  void add_driver_time(double s) { t_nav_ += s; }
  // The result so far; complete once done().
  EpisodeResult result() const;

 private:
  struct Loop;
  void capture();
  void follow_script();
  std::unique_ptr<Loop> loop_;
  const Scenario s_;
  nav::NavParams nav_params_;
  std::optional<cv::Point2f> target_click_;
  nav::Frame sensors_;
  CameraImage image_;
  Eigen::Isometry3d X_WC_;
  int64_t frame_ = 0;
  EpisodeResult res_;
  double t_nav_ = 0, wall_s_ = 0;
  bool decided_ = false;  // decide() was called for the current frame
};

// Runs one episode with the built-in navigator, or with `policy` when given (drive.mode =
// python needs one). Throws what Episode throws; everything else is an outcome. Observers see
// depth and instance ids only with outputs = kGroundTruth (the navigator needs neither).
EpisodeResult run_episode(const Scenario& s, const FrameObserver& observer = {},
                          const std::function<void(double t_s)>& progress = {},
                          Renderer::Outputs outputs = Renderer::Outputs::kColour,
                          const Policy& policy = {});

// Gap between the rover's footprint (an oriented rectangle in xy) and a rock's circle; <= 0 when
// they overlap. X_BW: world to rover body (the inverse of the rover's pose).
double footprint_gap(const Eigen::Isometry3d& X_BW, const RoverParams& r, const Rock& rock);

}  // namespace roverloop::sim
