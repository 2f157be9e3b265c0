#include "nav/ground.h"

#include <gtest/gtest.h>

#include <cmath>

#include "nav/behaviours.h"

namespace roverloop::nav {
namespace {

// A camera h above flat ground, tilted down by theta, driving forward at v: a point D ahead,
// L to the left and H above the ground is seen at a pixel with a TTC (docs/navigator.md).
struct Rig {
  CameraParams cam;  // the defaults: the webcam proposal, 0.27 m up, 12 degrees down
  double v = 0.2;
  struct Seen {
    cv::Point2f px;
    double ttc_s;
  };
  Seen see(double D, double L, double H) const {
    const double t = cam.tilt_deg * M_PI / 180, h = cam.height_m;
    const double x = -L, y = -D * std::sin(t) + (h - H) * std::cos(t),
                 z = D * std::cos(t) + (h - H) * std::sin(t);
    return {{static_cast<float>(cam.cx_px + cam.fx_px * x / z),
             static_cast<float>(cam.cy_px + cam.fy_px * y / z)},
            z / (v * std::cos(t))};
  }
  FoeResult foe() const {  // the direction of travel, (0, -sin, cos) in the camera frame
    FoeResult f;
    f.ok = true;
    f.foe = {static_cast<float>(cam.cx_px),
             static_cast<float>(cam.cy_px - cam.fy_px * std::tan(cam.tilt_deg * M_PI / 180))};
    return f;
  }
};

struct Scene {
  std::vector<FlowVector> flow;
  std::vector<FeatureTtc> ttc;
  void add(const Rig::Seen& s, double ttc_s) {
    flow.push_back({s.px, s.px});  // the ground model reads the current position and the TTC
    ttc.push_back({0.f, static_cast<float>(ttc_s), true});
  }
  void add(const Rig::Seen& s) { add(s, s.ttc_s); }
};

TEST(GroundModel, FitsTheGroundAndPlacesWhatStandsOnIt) {
  const Rig rig;
  Scene s;
  for (double D = 0.6; D <= 3.0; D += 0.3)
    for (double L = -0.8; L <= 0.8; L += 0.2) s.add(rig.see(D, L, 0.0));
  const size_t ground = s.flow.size();
  const double rock_h[] = {0.10, 0.15, 0.18};
  for (double H : rock_h) s.add(rig.see(0.5, 0.05, H));  // a rock ahead in the corridor
  s.add(rig.see(0.6, 0.6, 0.15));                        // a rock beside the path
  s.add(rig.see(8.0, 0.0, rig.cam.height_m), 1.0);       // a skyline feature, spurious TTC
  s.add(rig.see(0.5, 0.0, 0.22));                        // the top of a tall rock
  // a crest's skyline 2.6 m ahead whose TTC came out 5 times too short (measured on an
  // undulating plain): it is placed close by, just under the camera
  const Rig::Seen crest = rig.see(2.6, 0.0, 0.0);
  s.add(crest, crest.ttc_s / 5);

  GroundParams p;
  p.enabled = true;
  GroundModel model(p, rig.cam);
  std::vector<FeaturePlace> place;
  GroundFit fit;
  model.place(s.flow, s.ttc, rig.foe(), 1.3 * rig.v, place, fit);  // odometry 30 % high (slip)
  ASSERT_TRUE(fit.fitted);
  // the speed from vision; the prior (30 % high) pulls as 2 of 90 features do
  EXPECT_NEAR(fit.tz_mps, rig.v * std::cos(12 * M_PI / 180), 0.01 * rig.v);
  EXPECT_GT(
      fit.normal.dot(Eigen::Vector3d(0, std::cos(12 * M_PI / 180), std::sin(12 * M_PI / 180))),
      std::cos(1 * M_PI / 180));
  for (size_t i = 0; i < ground; ++i) {
    EXPECT_NEAR(place[i].height_m, 0.0, 0.01) << i;
    EXPECT_FALSE(place[i].obstacle) << "the ground ahead is no obstacle";
  }
  for (size_t k = 0; k < 3; ++k) {
    const FeaturePlace& r = place[ground + k];
    EXPECT_NEAR(r.height_m, rock_h[k], 0.01);
    EXPECT_NEAR(r.lateral_m, -0.05, 0.005);  // 5 cm left: X is + right
    EXPECT_TRUE(r.obstacle);
  }
  EXPECT_NEAR(place[ground + 3].lateral_m, -0.6, 0.01);
  EXPECT_FALSE(place[ground + 3].obstacle) << "outside the corridor";
  EXPECT_FALSE(place[ground + 4].obstacle) << "at the camera's height: the skyline";
  EXPECT_NEAR(place[ground + 5].height_m, 0.22, 0.01);
  EXPECT_FALSE(place[ground + 5].obstacle) << "within below_camera_m of the camera";
  const FeaturePlace& sky = place[ground + 6];
  EXPECT_GT(sky.height_m, p.min_height_m) << "a too-short TTC lifts the crest off the ground";
  EXPECT_LT(rig.cam.height_m - sky.height_m, p.below_camera_m) << "and up to the camera";
  EXPECT_GT(rig.cam.height_m - sky.height_m, 0.04) << "beyond the margin of 0.04 m";
  EXPECT_FALSE(sky.obstacle) << "the crest's skyline";
}

// A rock face that holds more corners than the ground around it (rock texture is busier than the
// regolith's) takes an unweighted fit: the face becomes the "ground" and stands on nothing. With
// the features of one cell sharing one weight, the face is one patch among the ground's and
// stands above it.
TEST(GroundModel, CellWeightsKeepADenseRockFaceFromTakingTheFit) {
  const Rig rig;
  Scene s;
  // the ground's TTCs scattered by up to 20 % (a fixed pattern), as tracking noise scatters them
  for (double D = 0.8; D <= 3.0; D += 0.45)
    for (double L = -0.8; L <= 0.81; L += 0.4) {
      const Rig::Seen g = rig.see(D, L, 0.0);
      s.add(g, g.ttc_s * (1 + 0.2 * std::sin(7.0 * static_cast<double>(s.flow.size()))));
    }
  const size_t ground = s.flow.size();
  constexpr int kRows = 11;  // a vertical face 1 m ahead, 0.20 m wide and 0.14 m tall
  for (int k = 0; k <= 10; ++k)
    for (int j = 0; j < kRows; ++j) s.add(rig.see(1.0, -0.1 + 0.02 * k, 0.014 * j));
  auto upper_face_flagged = [&](double cell_px, GroundFit& fit) {
    GroundParams p;
    p.enabled = true;
    p.fit_cell_px = cell_px;
    p.max_tilt_change_deg = 90;  // every fit is taken, however far it leaves the prior
    GroundModel model(p, rig.cam);
    std::vector<FeaturePlace> place;
    model.place(s.flow, s.ttc, rig.foe(), rig.v, place, fit);
    int upper = 0, flagged = 0;
    for (size_t i = ground; i < s.flow.size(); ++i) {
      const double H = 0.014 * static_cast<double>((i - ground) % kRows);
      if (H < 0.08) continue;
      ++upper;
      flagged += place[i].obstacle;
    }
    for (size_t i = 0; i < ground; ++i) EXPECT_FALSE(place[i].obstacle) << cell_px << " " << i;
    return static_cast<double>(flagged) / upper;
  };
  ASSERT_GT(s.flow.size() - ground, 3 * ground);
  GroundFit plain, weighted;
  const double without = upper_face_flagged(0, plain), with = upper_face_flagged(32, weighted);
  ASSERT_TRUE(weighted.fitted);
  EXPECT_LT(without, 0.2) << "the face took the unweighted fit";
  EXPECT_GT(with, 0.9);
  const Eigen::Vector3d prior(0, std::cos(12 * M_PI / 180), std::sin(12 * M_PI / 180));
  EXPECT_LT(plain.normal.dot(prior), std::cos(15 * M_PI / 180));
  EXPECT_GT(weighted.normal.dot(prior), std::cos(5 * M_PI / 180));
}

TEST(GroundModel, TooFewGroundFeaturesOrNoFoeFallBackOrPlaceNothing) {
  const Rig rig;
  Scene s;
  s.add(rig.see(0.5, 0.0, 0.15));
  s.add(rig.see(1.0, 0.2, 0.0));
  GroundParams p;
  p.enabled = true;
  GroundModel model(p, rig.cam);
  std::vector<FeaturePlace> place;
  GroundFit fit;
  model.place(s.flow, s.ttc, rig.foe(), rig.v, place, fit);
  EXPECT_FALSE(fit.fitted);
  EXPECT_NEAR(fit.tz_mps, rig.v * std::cos(12 * M_PI / 180), 1e-6) << "the prior: odometry";
  EXPECT_TRUE(place[0].obstacle) << "the prior places the rock as well";
  EXPECT_NEAR(place[0].height_m, 0.15, 0.005);
  FoeResult none;
  model.place(s.flow, s.ttc, none, rig.v, place, fit);
  ASSERT_EQ(place.size(), 2u);
  EXPECT_FALSE(place[0].obstacle) << "no FOE, no depth";
}

TEST(GroundModel, ATurnMovesTheCameraSideways) {
  CameraParams cam;
  const double t = cam.tilt_deg * M_PI / 180, yaw = 1.0;
  const cv::Vec3d gyro(0, -yaw * std::cos(t), -yaw * std::sin(t));  // body up, in camera axes
  EXPECT_NEAR(camera_speed(cam, 0.1, &gyro), std::hypot(0.1, yaw * cam.lever_m), 1e-12);
  EXPECT_DOUBLE_EQ(camera_speed(cam, -0.1, nullptr), 0.1);
}

TEST(ObstacleAvoidance, ConfirmFramesWaitForATriggerInFramesInARow) {
  AvoidParams p;
  p.ttc_threshold_s = 3;
  p.confirm_frames = 2;
  ObstacleAvoidance avoid(p);
  ClusterView near;
  near.centroid = {100, 150};
  near.members = near.left = 5;
  near.ttc.ok = true;
  near.ttc.value_s = 1.0f;
  ClusterView far = near;
  far.ttc.value_s = 10.0f;
  AvoidState s;
  avoid.update({near}, 280, s);
  EXPECT_FALSE(s.active) << "one frame is not enough";
  avoid.update({far}, 280, s);
  avoid.update({near}, 280, s);
  EXPECT_FALSE(s.active) << "the streak starts again";
  avoid.update({near}, 280, s);
  EXPECT_TRUE(s.active);
  EXPECT_EQ(s.direction, -1) << "features on the left: turn right";
}

}  // namespace
}  // namespace roverloop::nav
