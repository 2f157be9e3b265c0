// The attitude sensors: a silent sensor reads the truth; the gyro's white noise, turn-on bias and
// bias walk have their configured sizes; the heading is wrapped; the draws follow the seed.
#include "sim/attitude_sensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace roverloop::sim {
namespace {

SensorParams silent() {
  SensorParams p;
  p.gyro_noise_density_radps_rthz = 0;
  p.gyro_bias_radps = 0;
  p.gyro_bias_walk_radps_rts = 0;
  p.heading_noise_deg = 0;
  return p;
}

double rms(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v * v;
  return std::sqrt(s / static_cast<double>(x.size()));
}

TEST(AttitudeSensors, ASilentSensorReadsTheTruth) {
  AttitudeSensors s(silent(), 7);
  const Eigen::Vector3d w(0.1, -0.2, 0.3);
  EXPECT_EQ(s.gyro(w, 1.0 / 15), w);
  EXPECT_EQ(s.heading(0.5), 0.5);
  EXPECT_NEAR(s.heading(3 * M_PI / 2), -M_PI / 2, 1e-12);  // wrapped to (-pi, pi]
}

TEST(AttitudeSensors, TheGyrosWhiteNoiseIsItsDensityOverTheRootOfTheInterval) {
  SensorParams p = silent();
  p.gyro_noise_density_radps_rthz = 2e-4;
  AttitudeSensors s(p, 3);
  const double dt = 1.0 / 15;
  std::vector<double> err;
  for (int i = 0; i < 20000; ++i) err.push_back(s.gyro(Eigen::Vector3d::Zero(), dt).x());
  EXPECT_NEAR(rms(err), 2e-4 / std::sqrt(dt), 0.03 * 2e-4 / std::sqrt(dt));
}

TEST(AttitudeSensors, TheBiasStartsAtItsSpreadAndWalksLikeBrownianMotion) {
  SensorParams p = silent();
  p.gyro_bias_radps = 1e-3;
  std::vector<double> start;
  for (uint64_t seed = 0; seed < 2000; ++seed)
    start.push_back(AttitudeSensors(p, seed).gyro({0, 0, 0}, 0.1).z());
  EXPECT_NEAR(rms(start), 1e-3, 0.05e-3);

  p = silent();
  p.gyro_bias_walk_radps_rts = 1e-4;
  std::vector<double> after;  // the bias after 100 s in 300 steps: sigma = 1e-4 * sqrt(100)
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    AttitudeSensors s(p, seed);
    for (int i = 0; i < 300; ++i) s.gyro({0, 0, 0}, 100.0 / 300);
    after.push_back(s.bias_radps().y());
  }
  EXPECT_NEAR(rms(after), 1e-3, 0.06e-3);
  // the bias is in the reading: a constant offset, not fresh noise
  AttitudeSensors s(p, 5);
  for (int i = 0; i < 100; ++i) s.gyro({0, 0, 0}, 1.0);
  const Eigen::Vector3d b = s.bias_radps();
  EXPECT_NEAR((s.gyro({0, 0, 0}, 1e-6) - b).norm(), 0.0, 1e-6);
}

TEST(AttitudeSensors, TheHeadingsNoiseHasItsConfiguredSpread) {
  SensorParams p = silent();
  p.heading_noise_deg = 2.0;
  AttitudeSensors s(p, 11);
  std::vector<double> err;
  for (int i = 0; i < 20000; ++i) err.push_back(s.heading(1.0) - 1.0);
  EXPECT_NEAR(rms(err), 2.0 * M_PI / 180, 0.03 * 2.0 * M_PI / 180);
}

TEST(AttitudeSensors, TheSameSeedGivesTheSameReadingsAndAnotherSeedOthers) {
  const SensorParams p;  // the defaults
  AttitudeSensors a(p, 42), b(p, 42), c(p, 43);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d w(0.01 * i, 0, -0.02);
    const Eigen::Vector3d ga = a.gyro(w, 1.0 / 15), gb = b.gyro(w, 1.0 / 15),
                          gc = c.gyro(w, 1.0 / 15);
    ASSERT_EQ(ga, gb);
    ASSERT_NE(ga, gc);
    ASSERT_EQ(a.heading(0.3), b.heading(0.3));
  }
}

}  // namespace
}  // namespace roverloop::sim
