// The camera's geometry, without any rendering: the pinhole intrinsics with radial distortion,
// the mount on the chassis, and the wide pinhole view that a distorted camera is resampled from.
// Camera frame: x right, y down, z forward (OpenCV's).
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "sim/camera_params.h"

namespace roverloop::sim {

struct Intrinsics {
  double fx, fy, cx, cy;  // px
  int width, height;      // px
  double k1 = 0, k2 = 0;  // radial distortion (Brown), applied to normalised coordinates
  // fx = fy from the horizontal field of view; the principal point at the image centre
  static Intrinsics from(const CameraParams& p);
  // Pixel of a point in the camera frame (z > 0), distortion included.
  Eigen::Vector2d project(const Eigen::Vector3d& pc) const;
  // Normalised undistorted ray (x/z, y/z) of each pixel, CV_32FC2 (inverts the distortion).
  cv::Mat rays() const;
};

// The camera mount: camera frame in the chassis frame (mount_*_m, tilted down by tilt_deg).
Eigen::Isometry3d camera_in_body(const CameraParams& p);

// A camera with radial distortion is drawn as a pinhole view wide enough to hold every one of
// its pixels' rays, then resampled through `map`.
struct PinholeView {
  Intrinsics pinhole;  // no distortion; focal lengths shrunk so that it sees all of K's rays
  cv::Mat map;         // CV_32FC2: pixel of K -> its position in the pinhole image; empty when K
                       // has no distortion (the pinhole view is K itself)
};
PinholeView pinhole_view(const Intrinsics& K);

}  // namespace roverloop::sim
