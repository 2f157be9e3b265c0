// The virtual webcam: headless OSMesa, geometry against the pinhole model, determinism.
#include "sim/renderer.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "sim/ground_truth.h"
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
  // docs/domain.md section 4: ~377 px for 50 deg at 352 px
  EXPECT_NEAR(r.intrinsics().fx, 377.5, 0.5);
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

TEST(Renderer, ColourOnlyFramesEqualTheFramesWithGroundTruth) {
  // the closed loop renders colour only, `record` with ground truth: the navigator must see the
  // same frames in both, or a recording would not reproduce the run
  WorldScenario s = rock_ahead();
  s.world.terrain.rms_slope_deg = 4.0;
  World w(s);
  const Renderer::View v{w.rover().X_WB * camera_in_body(s.camera), w.rover().X_WB};
  CameraImage colour, truth;
  Renderer(s.camera, w, 3).render(v, v, colour, Renderer::Outputs::kColour);
  Renderer(s.camera, w, 3).render(v, v, truth, Renderer::Outputs::kGroundTruth);
  EXPECT_TRUE(colour.depth_m.empty());
  EXPECT_TRUE(colour.instances.empty());
  ASSERT_FALSE(truth.depth_m.empty());
  EXPECT_EQ(cv::norm(colour.rgb, truth.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(colour.gray, truth.gray, cv::NORM_INF), 0.0);
}

// A textured world for the flow tests: gentle relief and a few rocks, no sensor noise
WorldScenario textured() {
  WorldScenario s = rock_ahead();
  s.world.terrain.rms_slope_deg = 3.0;
  s.world.rocks.explicit_rocks.push_back({-5.0 + 3.0, -0.8, 0.4, 0.3, true});
  s.camera.read_noise_grey = 0;
  s.camera.electrons_per_grey = 0;
  return s;
}

// Two frames of the textured world: from the rover's start, then after the body moves by `step`.
struct FramePair {
  WorldScenario s = textured();
  World w{s};
  Renderer r{s.camera, w, 1};
  Eigen::Isometry3d X1, X2;
  CameraImage a, b;
  explicit FramePair(const Eigen::Isometry3d& step) {
    const Eigen::Isometry3d X_WB = w.rover().X_WB, X_WB2 = X_WB * step;
    X1 = X_WB * camera_in_body(s.camera);
    X2 = X_WB2 * camera_in_body(s.camera);
    r.render(X1, X_WB, a);
    r.render(X2, X_WB2, b);
  }
};

TEST(Renderer, CaptureBlursOverThePhysicsTicksOfTheExposure) {
  WorldScenario s = textured();
  s.camera.motion_blur_subframes = 4;
  s.camera.exposure_ms = 25;  // 6 ticks at 240 Hz
  s.physics.rate_hz = 240;
  World w(s);
  Renderer r(s.camera, w, 1);
  const Eigen::Isometry3d X_BC = camera_in_body(s.camera);
  auto pose = [&](int k) { return w.rover().X_WB * Eigen::Translation3d(0.01 * k, 0, 0); };
  CameraImage first, sharp, captured, expected;
  r.capture(pose(0), first, Renderer::Outputs::kColour);  // no history yet: no blur
  const Renderer::View v0{pose(0) * X_BC, pose(0)};
  r.render(v0, v0, sharp, Renderer::Outputs::kColour);
  EXPECT_EQ(cv::norm(first.rgb, sharp.rgb, cv::NORM_INF), 0.0);
  for (int k = 1; k <= 10; ++k) r.advance(pose(k));
  r.capture(pose(10), captured, Renderer::Outputs::kColour);
  // the shutter opened at the oldest of the last 6 ticks' poses, 5 ticks before it closed
  r.render({pose(5) * X_BC, pose(5)}, {pose(10) * X_BC, pose(10)}, expected,
           Renderer::Outputs::kColour);
  EXPECT_EQ(cv::norm(captured.rgb, expected.rgb, cv::NORM_INF), 0.0);
  r.render({pose(4) * X_BC, pose(4)}, {pose(10) * X_BC, pose(10)}, expected,
           Renderer::Outputs::kColour);
  EXPECT_GT(cv::norm(captured.rgb, expected.rgb, cv::NORM_INF), 0.0) << "a tick longer differs";
}

TEST(GroundTruth, WarpingTheNextFrameBackWithTheFlowReproducesTheFrame) {
  // forward 4 cm and a 1-degree turn to the left: a frame of driving while steering
  const FramePair pair(Eigen::Translation3d(0.04, 0, 0) *
                       Eigen::AngleAxisd(M_PI / 180, Eigen::Vector3d::UnitZ()));
  const Renderer& r = pair.r;
  const CameraImage &a = pair.a, &b = pair.b;
  const Eigen::Isometry3d &X1 = pair.X1, &X2 = pair.X2;
  const cv::Mat rays = r.intrinsics().rays();
  const FlowTruth f = flow_truth(r.intrinsics(), rays, a, X1, b, X2);
  cv::Mat map(f.flow.size(), CV_32FC2);
  for (int v = 0; v < map.rows; ++v)
    for (int u = 0; u < map.cols; ++u)
      map.at<cv::Vec2f>(v, u) =
          cv::Vec2f(static_cast<float>(u), static_cast<float>(v)) + f.flow.at<cv::Vec2f>(v, u);
  cv::Mat warped;
  cv::remap(b.gray, warped, map, cv::noArray(), cv::INTER_LINEAR);
  cv::Mat d_warp, d_none;
  cv::absdiff(warped, a.gray, d_warp);
  cv::absdiff(b.gray, a.gray, d_none);
  const double valid = cv::countNonZero(f.valid) / static_cast<double>(f.valid.total());
  EXPECT_GT(valid, 0.6);  // the sky is invalid
  const double mad_warp = cv::mean(d_warp, f.valid)[0], mad_none = cv::mean(d_none, f.valid)[0];
  EXPECT_LT(mad_warp, 3.0) << "grey levels";
  EXPECT_GT(mad_none, 3 * mad_warp) << "the frames must differ for the test to mean anything";
}

TEST(GroundTruth, FlowRadiatesFromTheTrueFoeUnderPureForwardMotion) {
  const FramePair pair(Eigen::Isometry3d(Eigen::Translation3d(0.05, 0, 0)));  // 5 cm straight on
  const WorldScenario& s = pair.s;
  const CameraImage &a = pair.a, &b = pair.b;
  const Eigen::Isometry3d &X1 = pair.X1, &X2 = pair.X2;
  const Intrinsics& K = pair.r.intrinsics();
  const auto foe = foe_truth(K, X1, X2);
  ASSERT_TRUE(foe.has_value());
  // driving along the chassis axis, the FOE sits f tan(tilt) above the centre (docs/domain.md
  // section 4)
  EXPECT_NEAR(foe->x(), K.cx, 0.5);
  EXPECT_NEAR(foe->y(), K.cy - K.fy * std::tan(s.camera.tilt_deg * M_PI / 180), 0.5);
  const FlowTruth f = flow_truth(K, K.rays(), a, X1, b, X2);
  int n = 0, radial = 0;
  for (int v = 0; v < f.flow.rows; ++v)
    for (int u = 0; u < f.flow.cols; ++u) {
      const cv::Vec2f d = f.flow.at<cv::Vec2f>(v, u);
      if (!f.valid.at<uint8_t>(v, u) || cv::norm(d) < 0.3) continue;
      const Eigen::Vector2d out = Eigen::Vector2d(u, v) - *foe;
      const double c = (out.x() * d[0] + out.y() * d[1]) / (out.norm() * cv::norm(d));
      ++n;
      radial += c > std::cos(2 * M_PI / 180);
    }
  ASSERT_GT(n, 10000);
  EXPECT_GT(radial, 0.99 * n);
  // and the time to contact of the ground ahead is its depth over the speed along the axis
  const cv::Mat ttc = ttc_truth(K.rays(), b, X1, X2, 0.25);  // 5 cm in 0.25 s: 0.2 m/s
  const int u = static_cast<int>(K.cx), v = K.height - 1;
  const double vz = 0.2 * std::cos(s.camera.tilt_deg * M_PI / 180);
  EXPECT_NEAR(ttc.at<float>(v, u), b.depth_m.at<float>(v, u) / vz, 0.01 * ttc.at<float>(v, u));
}

TEST(Renderer, LevelOfDetailKeepsTheViewWithoutCracks) {
  WorldScenario s = textured();
  s.world.terrain.rms_slope_deg = 6.0;
  World w(s);
  const Eigen::Isometry3d X_WC = w.rover().X_WB * camera_in_body(s.camera);
  CameraImage lod, full;
  Renderer(s.camera, w, 1).render(X_WC, w.rover().X_WB, lod);
  const double lod_px = s.camera.lod_error_px;
  s.camera.lod_error_px = 0;
  Renderer(s.camera, w, 1).render(X_WC, w.rover().X_WB, full);
  // Where the full terrain is ground and the LOD terrain sky, either the coarser level's
  // silhouette lies lower (by at most its height error, lod_error_px), or the LOD terrain has a
  // crack: then the pixel above it is ground.
  int both = 0, cracks = 0, worst_column = 0;
  std::vector<double> rel;
  for (int u = 0; u < full.depth_m.cols; ++u) {
    int column = 0;
    for (int v = 0; v < full.depth_m.rows; ++v) {
      const float a = lod.depth_m.at<float>(v, u), b = full.depth_m.at<float>(v, u);
      if (b > 0 && a == 0) {
        ++column;
        if (v > 0 && lod.depth_m.at<float>(v - 1, u) > 0) ++cracks;
      }
      if (a > 0 && b > 0) ++both, rel.push_back(std::abs(a - b) / b);
    }
    worst_column = std::max(worst_column, column);
  }
  ASSERT_GT(both, 50000);
  EXPECT_LT(cracks, 0.0002 * both) << cracks;
  EXPECT_LE(worst_column, std::ceil(lod_px) + 1);
  std::nth_element(rel.begin(), rel.begin() + static_cast<long>(rel.size() / 2), rel.end());
  EXPECT_LT(rel[rel.size() / 2], 0.005);
}

TEST(Renderer, TerrainLevelsMorphInsteadOfPopping) {
  // creep forward in 2 mm steps across level switches: a pixel's depth then changes by about the
  // step, except where a level switch snaps the terrain to its coarser shape (a pop), which the
  // morph prevents
  WorldScenario s = textured();
  s.world.terrain.rms_slope_deg = 6.0;
  s.world.rocks.explicit_rocks.clear();
  s.camera.lod_error_px = 8;  // coarse levels, so that a pop would be large
  World w(s);
  Renderer r(s.camera, w, 1);
  const Eigen::Isometry3d X_BC = camera_in_body(s.camera);
  CameraImage prev, cur;
  size_t switches = 0, prev_triangles = 0;
  double worst = 0;
  int most_jumps = 0;  // pixels whose depth changed by over 1 cm in one step, worst step
  for (int step = 0; step <= 150; ++step) {
    const Eigen::Isometry3d X_WB = w.rover().X_WB * Eigen::Translation3d(0.002 * step, 0, 0);
    r.render(X_WB * X_BC, X_WB, cur);
    const size_t triangles = r.last_triangles().terrain;
    if (step > 0) {
      switches += triangles != prev_triangles;
      int jumps = 0;
      for (int v = 1; v + 1 < cur.depth_m.rows; ++v)
        for (int u = 1; u + 1 < cur.depth_m.cols; ++u) {
          double lo = 1e9, hi = 0;  // skip silhouettes: depth edges in either frame
          for (const cv::Mat* d : {&prev.depth_m, &cur.depth_m})
            for (int dv = -1; dv <= 1; ++dv)
              for (int du = -1; du <= 1; ++du) {
                const double z = d->at<float>(v + dv, u + du);
                lo = std::min(lo, z), hi = std::max(hi, z);
              }
          if (lo <= 0 || hi > 1.02 * lo) continue;
          const double change = cur.depth_m.at<float>(v, u) - prev.depth_m.at<float>(v, u);
          worst = std::max(worst, std::abs(change));
          jumps += std::abs(change) > 0.01;
        }
      most_jumps = std::max(most_jumps, jumps);
    }
    prev_triangles = triangles;
    std::swap(prev, cur);
  }
  std::printf("%zu level changes, largest depth change %.4f m, most jumps %d\n", switches, worst,
              most_jumps);
  ASSERT_GE(switches, 3u);  // the walk did cross level switches
  // measured: 2.3 cm and 3 pixels with the morph, 4.6 cm and 7 pixels when levels just switch
  // (a step moves the camera by 2 mm; grazing ground and the far terrain make the rest)
  EXPECT_LT(worst, 0.035);
  EXPECT_LE(most_jumps, 4);
}

TEST(Renderer, RadialDistortionMovesPointsAsTheModelSays) {
  WorldScenario s = textured();
  s.camera.k1 = -0.2;
  World w(s);
  Renderer r(s.camera, w, 1);
  const Intrinsics& K = r.intrinsics();
  // project then back-project: the rays of the distorted pixels invert the distortion
  const cv::Mat rays = K.rays();
  for (const Eigen::Vector3d& pc :
       {Eigen::Vector3d(0.3, 0.2, 1.0), Eigen::Vector3d(-0.4, 0.3, 1)}) {
    const Eigen::Vector2d q = K.project(pc);
    const cv::Vec2f ray = rays.at<cv::Vec2f>(static_cast<int>(std::lround(q.y())),
                                             static_cast<int>(std::lround(q.x())));
    EXPECT_NEAR(ray[0], pc.x(), 1.5 / K.fx);
    EXPECT_NEAR(ray[1], pc.y(), 1.5 / K.fy);
  }
  // the distorted view still fills the frame (rendered wider, then resampled)
  const Eigen::Isometry3d X_WC = w.rover().X_WB * camera_in_body(s.camera);
  CameraImage img;
  r.render(X_WC, w.rover().X_WB, img);
  EXPECT_EQ(img.instances.at<uint16_t>(K.height - 1, 0), 0) << "a bottom corner sees the ground";
}

}  // namespace
}  // namespace roverloop::sim
