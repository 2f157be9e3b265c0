// Obstacles told from the ground (an extension of the paper, docs/navigator.md).
//
// For a point P = Z r, r = (x_n, y_n, 1) in normalised coordinates, on a plane n . P = h (n the
// plane's unit normal, pointing down, h the camera's height above it), 1/Z = (n . r) / h. The
// camera approaches at T_z along its axis, so a ground feature's inverse TTC is linear in r:
//   1 / tau = T_z / Z = g . r,   g = (T_z / h) n.
// The ground fit finds g by iteratively reweighted least squares (Tukey's biweight) over the
// features below the horizon, starting from, and held towards, the prior that the camera's tilt
// and the odometry speed give. From g: T_z = h |g| (the speed, as visual odometry) and n.
// Each feature with a TTC is then placed: Z = tau T_z, its drop below the camera D = n . P, its
// height above the ground H = h - D, and its offset right of the rover's centre line X = Z x_n.
// A feature is an obstacle when it lies in the rover's corridor (|X| under the half width),
// stands above the ground (H over min_height_m: the ground ahead, which comes closer than any
// threshold, is not an obstacle) and lies below the camera by a margin (D over below_camera_m).
// The margin is for the skyline: its features slide along the sky's edge as the terrain's
// silhouette changes, their TTCs come out 3 to 90 times too short, and a too-short TTC on a
// ray near the horizon places a feature close by and just under the camera (measured on an
// undulating plain: 0.16-0.26 m above the ground, the camera at 0.27 m).
// This replaces the paper's image-row cut (nav.avoid.roi_top / roi_bottom) with the rover's own
// geometry, and a cluster off to one side no longer turns the rover away from nothing.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "config/fields.h"
#include "nav/foe.h"
#include "nav/ttc.h"

namespace roverloop::nav {

// The camera the navigator assumes: pinhole intrinsics (for de-rotation and the ground model)
// and its height above the ground. In the closed loop these are the simulated camera's own.
struct CameraParams {
  double fx_px = 377.5, fy_px = 377.5;  // docs/domain.md section 4: the webcam proposal
  double cx_px = 175.5, cy_px = 139.5;
  double height_m = 0.27;  // camera above the ground the rover stands on
  double tilt_deg = 12.0;  // downward tilt of the optical axis from the ground plane
  double lever_m = 0.13;   // camera ahead of the point the rover turns about: a turn moves the
                           // camera sideways at yaw rate x lever
};
template <class V>
void visit_fields(CameraParams& p, V& v) {
  v.field({"fx_px", 1, 1e5, "px", "focal length x"}, p.fx_px);
  v.field({"fy_px", 1, 1e5, "px", "focal length y"}, p.fy_px);
  v.field({"cx_px", -1e5, 1e5, "px", "principal point x"}, p.cx_px);
  v.field({"cy_px", -1e5, 1e5, "px", "principal point y"}, p.cy_px);
  v.field({"height_m", 0.01, 100, "m", "camera height above the ground"}, p.height_m);
  v.field({"tilt_deg", -89, 89, "deg", "downward tilt of the optical axis"}, p.tilt_deg);
  v.field({"lever_m", -10, 10, "m", "camera ahead of the rover's turning centre"}, p.lever_m);
}

struct GroundParams {
  bool enabled = false;                 // the paper judges every cluster, in rows of interest
  double corridor_half_width_m = 0.25;  // half the rover's width (0.33 m) plus a margin
  double min_height_m = 0.06;           // lower features are the ground
  double below_camera_m = 0.08;         // higher features are the skyline's (or above the rover):
                                        // an obstacle feature stands at most h - 0.08 m high
  double speed_mps = 0.2;           // the rover's speed at a forward command of 1, when the frame
                                    // carries no odometry
  double min_ray_drop = 0.05;       // fit only features whose ray points this far below the
                                    // horizon of the prior ground (n . r, about 3 degrees)
  int min_fit_features = 12;        // fewer ground features: the prior alone
  int fit_iterations = 10;          // reweighting passes
  double tukey_c = 4.685;           // Tukey's constant, in robust standard deviations
  double prior_weight = 2.0;        // the prior counts as this many features
  double max_tilt_change_deg = 30;  // a fit whose normal leaves the prior's by more: the prior
  double fit_cell_px = 0;           // the fit weighs each feature by one over the number of fitted
                                    // features in its square cell of this side, so that a textured
                                    // rock face that holds many corners counts as one patch of
                                    // ground, not as many (0: every feature weighs 1)
};
template <class V>
void visit_fields(GroundParams& p, V& v) {
  v.field({"enabled", 0, 1, "", "an obstacle is a feature in the corridor above the ground"},
          p.enabled);
  v.field({"corridor_half_width_m", 0.01, 100, "m", "half width of the rover's corridor"},
          p.corridor_half_width_m);
  v.field({"min_height_m", 0, 100, "m", "least height above the ground of an obstacle"},
          p.min_height_m);
  v.field({"below_camera_m", 0, 100, "m", "an obstacle lies this far below the camera"},
          p.below_camera_m);
  v.field({"speed_mps", 0.001, 100, "m/s", "speed at forward command 1 without odometry"},
          p.speed_mps);
  v.field({"min_ray_drop", 0, 1, "", "fit features whose ray is this far below the horizon"},
          p.min_ray_drop);
  v.field({"min_fit_features", 3, 10000, "", "ground features the fit needs"}, p.min_fit_features);
  v.field({"fit_iterations", 1, 50, "", "reweighting passes of the ground fit"}, p.fit_iterations);
  v.field({"tukey_c", 1, 20, "", "Tukey's biweight constant, robust std devs"}, p.tukey_c);
  v.field({"prior_weight", 0, 1e6, "", "weight of the prior, in features"}, p.prior_weight);
  v.field({"max_tilt_change_deg", 0, 90, "deg", "largest fitted change of the ground normal"},
          p.max_tilt_change_deg);
  v.field({"fit_cell_px", 0, 1000, "px",
           "features in one cell of this side share one weight in the fit (0 = off)"},
          p.fit_cell_px);
}

// Where a feature with a TTC lies relative to the rover.
struct FeaturePlace {
  float lateral_m = 0.f;  // X: + right of the rover's centre line
  float height_m = 0.f;   // H: above the ground
  bool obstacle = false;
};

// The rover's yaw rate (rad/s, counter-clockwise seen from above) from a gyro rate in the camera
// frame: the rate about the ground's normal, (0, -cos tilt, -sin tilt) in the camera frame.
double yaw_rate(const CameraParams& cam, const cv::Vec3d& gyro_radps);

// The camera's speed (m/s): the rover's forward speed and, with a gyro rate (rad/s, camera
// frame), the sideways speed that a turn gives a camera ahead of the turning centre.
double camera_speed(const CameraParams& cam, double forward_mps, const cv::Vec3d* gyro_radps);

// The ground of one frame.
struct GroundFit {
  bool fitted = false;  // false: the prior (too few ground features, or a fit out of bounds)
  int features = 0;     // features fitted
  Eigen::Vector3d normal{0, 1, 0};  // unit, camera frame, pointing down
  double tz_mps = 0;                // the camera's speed along its axis
};

class GroundModel {
 public:
  // The parameters must pass config::check_ranges (the navigator checks all of its parameters).
  GroundModel(const GroundParams& p, const CameraParams& cam);
  void reserve(size_t features);  // later calls with at most this many allocate nothing

  // Fits the ground to the features with a TTC and places every flow vector (no TTC or no FOE:
  // obstacle = false). `speed_mps` is the camera's speed from odometry, the prior's.
  void place(const std::vector<FlowVector>& flow, const std::vector<FeatureTtc>& ttc,
             const FoeResult& foe, double speed_mps, std::vector<FeaturePlace>& out,
             GroundFit& fit);

 private:
  GroundParams p_;
  CameraParams cam_;
  Eigen::Vector3d prior_normal_;
  std::vector<Eigen::Vector3d> rays_;
  std::vector<double> inv_ttc_, residual_, abs_residual_;
  std::vector<double> weight_;   // each fitted feature's weight: one over its cell's count
  std::vector<int> cell_;        // each fitted feature's cell: its column, then its row
  std::vector<int> cell_count_;  // fitted features per cell
};

}  // namespace roverloop::nav
