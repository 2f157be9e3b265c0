#include "nav/foe.h"

#include <gtest/gtest.h>

#include "nav/navigator.h"
#include "tools/synthetic.h"

namespace roverloop::nav {
namespace {

std::vector<FlowVector> radial(cv::Point2f foe, float rate, int n) {
  std::vector<FlowVector> f;
  for (int i = 0; i < n; ++i) {
    const cv::Point2f p(20.f + 300.f * ((i * 37) % 101) / 101.f,
                        15.f + 250.f * ((i * 53) % 97) / 97.f);
    f.push_back({p, p + (p - foe) * rate});
  }
  return f;
}

TEST(Foe, ExactRadialFlowGivesTheFoe) {
  FoeEstimator est(FoeParams{});
  FoeResult r;
  est.estimate(radial({201.5f, 97.25f}, 0.02f, 60), r);
  ASSERT_TRUE(r.ok) << to_string(r.status);
  EXPECT_NEAR(r.foe.x, 201.5, 1e-3);
  EXPECT_NEAR(r.foe.y, 97.25, 1e-3);
  EXPECT_LT(r.residual_px, 1e-3);
  EXPECT_TRUE(r.expanding);
  EXPECT_EQ(r.vectors_used, 60);
}

TEST(Foe, ThePapersPrintedEquationFourIsAMisprint) {
  // eq. 4 as printed: a = -y/n, b = -x/n, c = (u y - v x)/n. On exact radial flow its
  // least-squares point is not the FOE, which is why foe.cc uses the line constraint.
  const cv::Point2f foe(201.5f, 97.25f);
  double ata[3] = {0, 0, 0}, atc[2] = {0, 0};
  for (const FlowVector& f : radial(foe, 0.02f, 60)) {
    const double u = f.to.x - f.from.x, v = f.to.y - f.from.y, n = std::hypot(u, v);
    const double a = -f.from.y / n, b = -f.from.x / n, c = (u * f.from.y - v * f.from.x) / n;
    ata[0] += a * a, ata[1] += a * b, ata[2] += b * b, atc[0] += a * c, atc[1] += b * c;
  }
  const double det = ata[0] * ata[2] - ata[1] * ata[1];
  const cv::Point2d printed((ata[2] * atc[0] - ata[1] * atc[1]) / det,
                            (ata[0] * atc[1] - ata[1] * atc[0]) / det);
  EXPECT_GT(cv::norm(printed - cv::Point2d(foe)), 20.0);
  // the estimator's line constraint (a = -v/n, b = u/n) on the same flow finds the FOE
  FoeEstimator est(FoeParams{});
  FoeResult r;
  est.estimate(radial(foe, 0.02f, 60), r);
  ASSERT_TRUE(r.ok) << to_string(r.status);
  EXPECT_LT(cv::norm(cv::Point2d(r.foe) - cv::Point2d(foe)), 1e-2);
  EXPECT_GT(cv::norm(printed - cv::Point2d(r.foe)), 20.0);
}

TEST(Foe, TrimsBadTracks) {
  auto flow = radial({176.f, 120.f}, 0.03f, 80);
  flow[3].to = flow[3].from + cv::Point2f(5, -7);  // two gross outliers
  flow[40].to = flow[40].from + cv::Point2f(-6, 0);
  FoeEstimator est(FoeParams{});
  FoeResult r;
  est.estimate(flow, r);
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.foe.x, 176.0, 0.1);
  EXPECT_NEAR(r.foe.y, 120.0, 0.1);
  EXPECT_EQ(r.vectors_used, 78);
}

TEST(Foe, DegenerateInputsSayWhy) {
  FoeEstimator est(FoeParams{});
  FoeResult r;
  est.estimate({}, r);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.status, FoeStatus::kTooFewVectors);
  est.estimate(radial({100, 100}, 0.0001f, 50), r);  // vectors far under 0.3 px
  EXPECT_EQ(r.status, FoeStatus::kNoMotion);
  std::vector<FlowVector> parallel;
  for (int i = 0; i < 50; ++i)
    parallel.push_back({{10.f + 6 * i, 50.f + 3 * i}, {13.f + 6 * i, 50.f + 3 * i}});
  est.estimate(parallel, r);
  EXPECT_EQ(r.status, FoeStatus::kNearParallel);
  EXPECT_FALSE(r.ok);
}

TEST(Foe, ZoomAboutAKnownFoeWithinTwoPixels) {
  // the camera translates forward and to the right: the FOE is off the image centre
  synth::Scene s;
  s.velocity_m_per_frame = {0.012, -0.006, 0.08};
  s.planes.push_back({4.0, {}, 150.0, 9});
  synth::SceneRenderer r(s);
  Navigator nav(NavParams{});
  for (int i = 0; i < 6; ++i) {
    const Decision& d =
        nav.step({r.render(i), i / s.fps, std::nullopt, std::nullopt, std::nullopt});
    if (i == 0) continue;
    ASSERT_TRUE(d.foe.ok) << i << " " << to_string(d.foe.status);
    EXPECT_NEAR(d.foe.foe.x, r.true_foe().x, 2.0) << i;
    EXPECT_NEAR(d.foe.foe.y, r.true_foe().y, 2.0) << i;
  }
}

}  // namespace
}  // namespace roverloop::nav
