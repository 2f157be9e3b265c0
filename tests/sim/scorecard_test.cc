// The perception scorecard on known cases: exact flow scores no error, a known offset scores
// itself, and a rendered frame pair scored with its own true flow and a shifted FOE.
#include "sim/scorecard.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_scenarios.h"

namespace roverloop::sim {
namespace {

FlowTruth uniform_flow(int w, int h, cv::Vec2f f) {
  return {cv::Mat(h, w, CV_32FC2, cv::Scalar(f[0], f[1])), cv::Mat(h, w, CV_8U, cv::Scalar(255))};
}

TEST(Scorecard, ExactFlowScoresNoErrorAndAnOffsetScoresItself) {
  const FlowTruth t = uniform_flow(100, 80, {1.25f, -0.5f});
  std::vector<cv::Point2f> from, exact, off;
  for (float y = 15.5f; y < 65; y += 10)
    for (float x = 15.25f; x < 85; x += 10) {
      from.push_back({x, y});
      exact.push_back({x + 1.25f, y - 0.5f});
      off.push_back({x + 1.25f + 3.f, y - 0.5f + 4.f});
    }
  std::vector<float> e;
  flow_errors(from, exact, t, 10, e);
  FlowStats stats(80, 40);
  for (size_t i = 0; i < e.size(); ++i) {
    ASSERT_FALSE(std::isnan(e[i]));
    EXPECT_NEAR(e[i], 0.f, 1e-5f);
    stats.add(from[i].y, e[i]);
  }
  EXPECT_EQ(stats.overall(1, 3).vectors, from.size());
  EXPECT_NEAR(stats.overall(1, 3).median_px, 0.0, 1e-5);
  flow_errors(from, off, t, 10, e);
  FlowStats wrong(80, 40);
  for (size_t i = 0; i < e.size(); ++i) {
    EXPECT_NEAR(e[i], 5.f, 1e-4f);
    wrong.add(from[i].y, e[i]);
  }
  const FlowStats::Band all = wrong.overall(1, 3);
  EXPECT_NEAR(all.median_px, 5.0, 1e-4);
  EXPECT_DOUBLE_EQ(all.over_wrong, 1.0);
  const auto bands = wrong.bands(1, 3);
  ASSERT_EQ(bands.size(), 2u);
  EXPECT_GT(bands[0].vectors, 0u);
  EXPECT_GT(bands[1].vectors, 0u);
}

TEST(Scorecard, VectorsWithoutTruthOrLeavingTheImageAreNotScored) {
  FlowTruth t = uniform_flow(100, 80, {0.f, 20.f});  // everything moves 20 px down
  t.valid.at<uint8_t>(30, 30) = 0;
  std::vector<cv::Point2f> from = {{30.f, 30.f}, {50.f, 30.f}, {50.f, 55.f}}, to = from;
  std::vector<float> e;
  flow_errors(from, to, t, 10, e);
  EXPECT_TRUE(std::isnan(e[0])) << "no truth at its start (only its pixel is invalid)";
  EXPECT_NEAR(e[1], 20.f, 1e-4f);
  EXPECT_TRUE(std::isnan(e[2])) << "its true end point (50, 75) lies within 10 px of the edge";
  cv::Mat apart(80, 100, CV_8U, cv::Scalar(0));
  apart.at<uint8_t>(30, 50) = 255;
  flow_errors(from, to, t, 10, e, apart);
  EXPECT_TRUE(std::isinf(e[1])) << "scored apart";
}

TEST(Scorecard, TrueFlowIsBilinearBetweenPixels) {
  FlowTruth t = uniform_flow(4, 4, {0.f, 0.f});
  t.flow.at<cv::Vec2f>(1, 2) = {4.f, 0.f};
  const auto f = true_flow_at(t, {1.5f, 1.f});
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->x, 2.f, 1e-6f);
  t.valid.at<uint8_t>(2, 1) = 0;  // a neighbour unknown: the nearest pixel's
  const auto g = true_flow_at(t, {1.6f, 1.2f});
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->x, 4.f, 1e-6f);
}

TEST(Scorecard, NearSkyIsTheSkyGrownByTheWindow) {
  cv::Mat ids(20, 20, CV_16U, cv::Scalar(0));
  ids.rowRange(0, 5).setTo(kSkyId);
  const cv::Mat m = near_sky(ids, 3);
  EXPECT_NE(m.at<uint8_t>(7, 10), 0);
  EXPECT_EQ(m.at<uint8_t>(8, 10), 0);
}

TEST(Scorecard, FoeAndTtcErrors) {
  EXPECT_DOUBLE_EQ(foe_error_px({100.f, 50.f}, Eigen::Vector2d(103, 54)), 5.0);
  cv::Mat ttc(10, 10, CV_32F, cv::Scalar(4.f));
  ttc.at<float>(0, 0) = std::numeric_limits<float>::infinity();
  EXPECT_NEAR(cluster_ttc_error(3.0, {{2.f, 2.f}, {5.f, 5.f}, {0.f, 0.f}}, ttc), 0.25, 1e-9);
  EXPECT_TRUE(std::isnan(cluster_ttc_error(3.0, {{0.f, 0.f}}, ttc)));
}

// A rendered frame pair of forward motion, scored through the Scorecard as an episode would.
TEST(Scorecard, ARenderedPairScoresItsTrueFlowAsExactAndAShiftedFoeByItsShift) {
  Scenario s;
  static_cast<WorldScenario&>(s) = testing_scenarios::flat();
  s.world.terrain.rms_slope_deg = 2;
  World w(s);
  Renderer r(s.camera, w, 1);
  const Intrinsics& K = r.intrinsics();
  const Eigen::Isometry3d X_WB = w.rover().X_WB, X_WB2 = X_WB * Eigen::Translation3d(0.03, 0, 0);
  const Eigen::Isometry3d X1 = X_WB * camera_in_body(s.camera),
                          X2 = X_WB2 * camera_in_body(s.camera);
  CameraImage a, b;
  r.render(X1, X_WB, a);
  r.render(X2, X_WB2, b);
  const FlowTruth truth = flow_truth(K, K.rays(), a, X1, b, X2);
  const Eigen::Vector2d foe = *foe_truth(K, X1, X2);

  nav::Decision d1, d2;
  d1.frame = 0;
  d2.frame = 1;
  d2.dt_s = 1.0 / 7;
  for (int v = 150; v < 270; v += 12)
    for (int u = 20; u < 330; u += 15) {
      const cv::Point2f p(static_cast<float>(u) + 0.3f, static_cast<float>(v) + 0.6f);
      const auto f = true_flow_at(truth, p);
      if (!f) continue;
      d2.flow.push_back({p, p + *f});
      d2.tracked_from.push_back(p);
    }
  d2.foe.ok = true;
  d2.foe.foe = cv::Point2f(static_cast<float>(foe.x() + 6), static_cast<float>(foe.y() - 8));
  Scorecard score(s);
  TrajectoryRow row;
  score.add({w, a, d1, X1, row, K});
  row.t_s = 1.0 / 7;
  const FrameScore& f = score.add({w, b, d2, X2, row, K});
  ASSERT_GT(f.scored, 100);
  EXPECT_LT(f.median_error_px, 0.01);
  EXPECT_EQ(f.wrong, 0);
  ASSERT_TRUE(f.foe_error_px);
  EXPECT_NEAR(*f.foe_error_px, 10.0, 1e-3);
  EXPECT_FALSE(f.trigger);
  EXPECT_EQ(f.hazard_in_reach, 0) << "no rock in this world";
  const ScoreSummary sum = score.summary(0.03);
  EXPECT_EQ(sum.flow.over_wrong, 0.0);
  EXPECT_EQ(sum.false_alarms, 0);
  EXPECT_TRUE(sum.has_camera);
  EXPECT_GT(sum.camera.vectors, 50u) << "stock LK scored on the same frames";
}

}  // namespace
}  // namespace roverloop::sim
