// The camera's geometry without GL: intrinsics from the field of view, the mount, distortion and
// its inverse, and the wide pinhole view a distorted camera is resampled from.
#include "sim/camera_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace roverloop::sim {
namespace {

TEST(CameraModel, IntrinsicsFollowTheFieldOfViewWithTheCentreMidImage) {
  CameraParams p;
  p.width_px = 352;
  p.height_px = 280;
  p.hfov_deg = 50;
  const Intrinsics K = Intrinsics::from(p);
  EXPECT_NEAR(K.fx, 176.0 / std::tan(25 * M_PI / 180), 1e-9);  // ~377.4 px
  EXPECT_EQ(K.fx, K.fy);
  EXPECT_EQ(K.cx, 175.5);
  EXPECT_EQ(K.cy, 139.5);
  // a point on the ray through the right edge of the field of view lands half a pixel outside
  // the last column's centre
  const Eigen::Vector2d q = K.project({std::tan(25 * M_PI / 180), 0, 1});
  EXPECT_NEAR(q.x(), 351.5, 1e-9);
}

TEST(CameraModel, TheMountTiltsTheOpticalAxisDownAndPutsCameraXToTheRight) {
  CameraParams p;
  p.tilt_deg = 12;
  const Eigen::Isometry3d X_BC = camera_in_body(p);
  const double t = 12 * M_PI / 180;
  EXPECT_TRUE(X_BC.linear().col(2).isApprox(Eigen::Vector3d(std::cos(t), 0, -std::sin(t))));
  EXPECT_TRUE(X_BC.linear().col(0).isApprox(Eigen::Vector3d(0, -1, 0)));  // body y is left
  EXPECT_NEAR(X_BC.linear().determinant(), 1.0, 1e-12);
  EXPECT_TRUE(X_BC.translation().isApprox(Eigen::Vector3d(p.mount_x_m, p.mount_y_m, p.mount_z_m)));
}

TEST(CameraModel, RaysInvertTheDistortedProjection) {
  CameraParams p;
  p.k1 = -0.15;
  p.k2 = 0.02;
  const Intrinsics K = Intrinsics::from(p);
  const cv::Mat rays = K.rays();
  double worst = 0;
  for (int v = 0; v < K.height; v += 7)
    for (int u = 0; u < K.width; u += 7) {
      const cv::Vec2f r = rays.at<cv::Vec2f>(v, u);
      const Eigen::Vector2d q = K.project({r[0], r[1], 1.0});
      worst = std::max(worst, (q - Eigen::Vector2d(u, v)).norm());
    }
  EXPECT_LT(worst, 1e-3) << "px";
  // barrel distortion: the corner's ray is wider than the pinhole's
  EXPECT_GT(std::abs(rays.at<cv::Vec2f>(0, 0)[0]), std::abs((0 - K.cx) / K.fx) + 0.01);
}

TEST(CameraModel, ThePinholeViewHoldsEveryRayOfTheDistortedCamera) {
  CameraParams p;
  const PinholeView plain = pinhole_view(Intrinsics::from(p));
  EXPECT_TRUE(plain.map.empty());
  EXPECT_EQ(plain.pinhole.fx, Intrinsics::from(p).fx);
  p.k1 = -0.15;
  const Intrinsics K = Intrinsics::from(p);
  const PinholeView wide = pinhole_view(K);
  EXPECT_EQ(wide.pinhole.k1, 0.0);
  EXPECT_LT(wide.pinhole.fx, K.fx);  // wider
  double lo = 1e9, hi = -1e9;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const cv::Vec2f m = wide.map.at<cv::Vec2f>(v, u);
      lo = std::min({lo, static_cast<double>(m[0]), static_cast<double>(m[1])});
      hi = std::max(hi, m[0] - (K.width - 0.5));
      hi = std::max(hi, m[1] - (K.height - 0.5));
    }
  EXPECT_GE(lo, -0.5 - 1e-3);  // inside the pinhole image, to its pixels' outer edges
  EXPECT_LE(hi, 1e-3);
}

}  // namespace
}  // namespace roverloop::sim
