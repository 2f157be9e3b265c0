// The oracle (nav.perception = oracle): what a perfect vision front end would hand the
// navigator's behaviours, from the renderer's ground truth. Features on a regular grid over the
// image, each with where it was a frame before (the static scene seen from the previous camera
// pose), its true time to contact, and whether it lies on a hazard rock; the true focus of
// expansion of the camera's translation. The same behaviours then run on it, which gives the
// upper bound of the reactive strategy: a failure the oracle shares is the strategy's, one it
// avoids is the perception's (docs/navigator.md, section 6).
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "nav/navigator.h"
#include "sim/camera_image.h"
#include "sim/camera_model.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace roverloop::sim {

class Oracle {
 public:
  // Samples the image of camera K on a grid as dense as the navigator's corner detector may place
  // its corners (nav.corners.min_distance_px apart, nav.corners.border_px from the edges), so
  // that no rock goes unseen for want of texture. A feature on a rock taller than the scenario's
  // hazard height is an obstacle; with the ground model on (nav.ground.enabled), only inside the
  // rover's corridor (|x| under nav.ground.corridor_half_width_m in the camera frame), the
  // question the ground model answers from vision.
  Oracle(const Scenario& s, const Intrinsics& K, const World& world);

  // The perception of frame t (its depth and ids, the camera at X_WC_now) after the camera moved
  // from X_WC_prev over dt_s. Features whose point lay behind the previous camera or outside its
  // image are left out (no tracker could have followed them).
  void perceive(const CameraImage& now, const Eigen::Isometry3d& X_WC_prev,
                const Eigen::Isometry3d& X_WC_now, double dt_s, nav::GivenPerception& out) const;

 private:
  Intrinsics K_;
  cv::Mat rays_;                 // CV_32FC2 normalised ray of each pixel
  int stride_ = 1;               // grid spacing (px)
  int border_ = 0;               // no samples this close to the image edge (px)
  double max_ttc_s_ = 0;         // nav.ttc.max_ttc_s: the clamp the navigator uses
  double corridor_m_ = 0;        // half width of the obstacles' corridor; 0: no corridor
  std::vector<uint8_t> hazard_;  // by instance id: 1 for a rock taller than the hazard height
};

}  // namespace roverloop::sim
