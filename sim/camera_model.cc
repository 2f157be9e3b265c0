#include "sim/camera_model.h"

#include <algorithm>
#include <cmath>

namespace roverloop::sim {

Intrinsics Intrinsics::from(const CameraParams& p) {
  const double f = 0.5 * p.width_px / std::tan(0.5 * p.hfov_deg * M_PI / 180.0);
  return {f,    f,   0.5 * (p.width_px - 1), 0.5 * (p.height_px - 1), p.width_px, p.height_px,
          p.k1, p.k2};
}

Eigen::Vector2d Intrinsics::project(const Eigen::Vector3d& pc) const {
  const double x = pc.x() / pc.z(), y = pc.y() / pc.z(), r2 = x * x + y * y;
  const double d = 1 + k1 * r2 + k2 * r2 * r2;
  return {fx * x * d + cx, fy * y * d + cy};
}

cv::Mat Intrinsics::rays() const {
  cv::Mat m(height, width, CV_32FC2);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const double xd = (u - cx) / fx, yd = (v - cy) / fy;
      double x = xd, y = yd;
      for (int it = 0; it < 20 && (k1 != 0 || k2 != 0); ++it) {  // fixed-point undistortion
        const double r2 = x * x + y * y;
        const double d = 1 + k1 * r2 + k2 * r2 * r2;
        x = xd / d;
        y = yd / d;
      }
      m.at<cv::Vec2f>(v, u) = cv::Vec2f(static_cast<float>(x), static_cast<float>(y));
    }
  return m;
}

Eigen::Isometry3d camera_in_body(const CameraParams& p) {
  const double t = p.tilt_deg * M_PI / 180.0;
  Eigen::Matrix3d R;  // columns: camera x (right), y (down), z (forward) in the body frame
  R.col(2) = Eigen::Vector3d(std::cos(t), 0, -std::sin(t));
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = R.col(2).cross(R.col(0));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = Eigen::Vector3d(p.mount_x_m, p.mount_y_m, p.mount_z_m);
  return X;
}

PinholeView pinhole_view(const Intrinsics& K) {
  PinholeView out{K, {}};
  if (K.k1 == 0 && K.k2 == 0) return out;
  Intrinsics& P = out.pinhole;
  P.k1 = P.k2 = 0;
  const cv::Mat rays = K.rays();
  double reach = 0;  // largest |x| / x_max, |y| / y_max over the output's rays
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const cv::Vec2f r = rays.at<cv::Vec2f>(v, u);
      reach = std::max(
          {reach, std::abs(r[0]) * K.fx / (K.cx + 0.5), std::abs(r[1]) * K.fy / (K.cy + 0.5)});
    }
  P.fx = K.fx / std::max(1.0, reach);
  P.fy = K.fy / std::max(1.0, reach);
  out.map.create(K.height, K.width, CV_32FC2);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const cv::Vec2f r = rays.at<cv::Vec2f>(v, u);
      out.map.at<cv::Vec2f>(v, u) =
          cv::Vec2f(static_cast<float>(P.fx * r[0] + P.cx), static_cast<float>(P.fy * r[1] + P.cy));
    }
  return out;
}

}  // namespace roverloop::sim
