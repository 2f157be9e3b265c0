// The virtual webcam: headless OSMesa, geometry against the pinhole model, determinism.
#include "sim/renderer.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "test_scenarios.h"

namespace roverloop::sim {
namespace {

WorldScenario rock_ahead() {
  WorldScenario s = testing_scenarios::flat();
  s.world.rocks.explicit_rocks = {{-5.0 + 2.5, 0.3, 0.3, 0.2, false}};
  return s;
}

TEST(Renderer, RunsHeadlessAndReportsTheGlImplementation) {
  ASSERT_EQ(std::getenv("DISPLAY") == nullptr || std::string(std::getenv("DISPLAY")).empty(), true);
  const WorldScenario s = rock_ahead();
  World w(s);
  Renderer r(s.camera, w, 1);
  EXPECT_NE(r.gl_info().find("Core Profile"), std::string::npos) << r.gl_info();
  EXPECT_NEAR(r.intrinsics().fx, 377.5, 0.5);  // DOMAIN.md 4: ~377 px for 50 deg at 352 px
}

TEST(Renderer, ARockProjectsWherePinholeModelSaysWithItsDepth) {
  WorldScenario s = rock_ahead();
  s.camera.read_noise_grey = 0;
  World w(s);
  Renderer r(s.camera, w, 1);
  const Eigen::Isometry3d X_WC = w.rover().X_WB * camera_in_body(s.camera);
  CameraImage img;
  r.render(X_WC, w.rover().X_WB, img);
  // the top of the rock: a point of its mesh, projected
  const Rock& rock = w.rocks()[0];
  Eigen::Vector3d top = w.rock_pose(rock) * Eigen::Vector3d(0, 0, 0.5 * rock.height_m);
  const Eigen::Vector3d pc = X_WC.inverse() * top;
  const Intrinsics& K = r.intrinsics();
  const double u = K.fx * pc.x() / pc.z() + K.cx, v = K.fy * pc.y() / pc.z() + K.cy;
  ASSERT_GT(u, 0);
  ASSERT_LT(u, K.width - 1);
  // the rock's pixels: their centroid column matches, the depth near the centre is the distance
  double su = 0, n = 0;
  for (int y = 0; y < img.instances.rows; ++y)
    for (int x = 0; x < img.instances.cols; ++x)
      if (img.instances.at<uint16_t>(y, x) == rock.id) su += x, n += 1;
  ASSERT_GT(n, 50);
  EXPECT_NEAR(su / n, u, 3.0);  // a convex rock is not symmetric: a few pixels
  const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
  ASSERT_EQ(img.instances.at<uint16_t>(iv, iu), rock.id);
  // the surface at that pixel lies in front of the rock's centre line, within its radius
  const double depth = img.depth_m.at<float>(iv, iu);
  EXPECT_LT(depth, pc.z() + 0.01);
  EXPECT_GT(depth, pc.z() - 0.6 * rock.diameter_m);
  // flat ground below the horizon: depth at the bottom row matches the ray-plane intersection
  const int y = K.height - 1, x = static_cast<int>(K.cx);
  ASSERT_EQ(img.instances.at<uint16_t>(y, x), 0);
  const Eigen::Vector3d ray =
      X_WC.linear() * Eigen::Vector3d((x - K.cx) / K.fx, (y - K.cy) / K.fy, 1.0);
  const double t = -X_WC.translation().z() / ray.z();  // ground at z = 0 (flat terrain)
  EXPECT_NEAR(img.depth_m.at<float>(y, x), t, 0.01 * t);
}

TEST(Renderer, SameSceneAndSeedRenderByteIdenticalFramesNoiseIncluded) {
  const WorldScenario s = rock_ahead();
  World w(s);
  const Eigen::Isometry3d X_WC = w.rover().X_WB * camera_in_body(s.camera);
  CameraImage a, b, c;
  {
    Renderer r(s.camera, w, 5);
    r.render(X_WC, w.rover().X_WB, a);
  }
  {
    Renderer r(s.camera, w, 5);
    r.render(X_WC, w.rover().X_WB, b);
    r.render(X_WC, w.rover().X_WB, c);  // the next frame draws new noise
  }
  EXPECT_EQ(cv::norm(a.rgb, b.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.depth_m, b.depth_m, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(b.rgb, c.rgb, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace roverloop::sim
