// The closed loop: determinism, read-only observers, the loop's timing, and outcomes.
#include "sim/episode.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "nav/overlay.h"
#include "sim/ground_truth.h"
#include "sim/oracle.h"
#include "sim/scenario_file.h"

namespace roverloop::sim {
namespace {

Scenario load(const std::string& name, const std::vector<std::string>& set = {}) {
  const std::string path = std::string(ROVERLOOP_SOURCE_DIR) + "/scenarios/" + name + ".yaml";
  return read_scenario<Scenario>(load_layered(path, set), path);
}

void expect_same(const EpisodeResult& a, const EpisodeResult& b) {
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_EQ(a.cause, b.cause);
  EXPECT_EQ(a.end_time_s, b.end_time_s);
  EXPECT_EQ(a.metrics.distance_m, b.metrics.distance_m);
  EXPECT_EQ(a.metrics.min_clearance_m, b.metrics.min_clearance_m);
  EXPECT_EQ(a.metrics.avoidance_manoeuvres, b.metrics.avoidance_manoeuvres);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    const TrajectoryRow &p = a.trajectory[i], &q = b.trajectory[i];
    ASSERT_EQ(p.x_m, q.x_m) << "frame " << i;
    ASSERT_EQ(p.y_m, q.y_m) << "frame " << i;
    ASSERT_EQ(p.yaw_deg, q.yaw_deg) << "frame " << i;
    ASSERT_EQ(p.cmd_turn, q.cmd_turn) << "frame " << i;
    ASSERT_EQ(p.behaviour, q.behaviour) << "frame " << i;
  }
}

TEST(Episode, SameScenarioAndSeedGiveTheSameTrajectoryAndMetrics) {
  const Scenario s = load("rock_ahead", {"limits.max_time_s=25"});
  const EpisodeResult a = run_episode(s), b = run_episode(s);
  EXPECT_GT(a.metrics.avoidance_manoeuvres, 0) << "the test should exercise the navigator";
  expect_same(a, b);
  Scenario other = s;
  other.seed += 1;  // another seed: another camera noise, another trajectory
  const EpisodeResult c = run_episode(other);
  bool differs = c.trajectory.size() != a.trajectory.size();
  for (size_t i = 0; !differs && i < a.trajectory.size(); ++i)
    differs = a.trajectory[i].x_m != c.trajectory[i].x_m;
  EXPECT_TRUE(differs);
}

TEST(Episode, ObserversDoNotChangeTheTrajectory) {
  const Scenario s = load("rock_ahead", {"limits.max_time_s=8"});
  const EpisodeResult plain = run_episode(s);
  int frames = 0;
  cv::Mat overlay;
  const EpisodeResult watched = run_episode(s, [&](const FrameView& v) {
    nav::draw_overlay(v.image.gray, v.decision, overlay);  // what `run` does for the video
    ++frames;
    return true;
  });
  EXPECT_EQ(frames, watched.metrics.frames);
  expect_same(plain, watched);
}

TEST(Episode, CameraTicksAtItsRateAndLatencyDelaysTheCommand) {
  Scenario s = load("open_plain", {"limits.max_time_s=3", "loop.nav_latency_s=0.5"});
  const EpisodeResult r = run_episode(s);
  EXPECT_EQ(r.outcome, "timeout");
  // 3 s at 7 fps: frames at 0, 1/7, ... up to but not including 3 s
  EXPECT_EQ(r.metrics.frames, 21);
  // no decision reaches the tracks before 0.5 s; the first one (cruise) right after it
  double first_motion = -1;
  for (const TrajectoryRow& row : r.trajectory)
    if (first_motion < 0 && row.belt_left_mps != 0.0) first_motion = row.t_s;
  EXPECT_GE(first_motion, 0.5);
  EXPECT_LT(first_motion, 0.5 + 2.0 / 7.0);
}

TEST(Episode, AScriptDrivesTheTracksWhileTheNavigatorOnlyWatches) {
  Scenario s = load("open_plain", {"limits.max_time_s=4"});
  s.drive.mode = "script";
  s.drive.script = {{0.0, 1.0, 0.0}, {2.0, 0.0, 1.0}};  // straight for 2 s, then turn in place
  const EpisodeResult r = run_episode(s);
  ASSERT_EQ(r.outcome, "timeout");
  double yaw_at_2 = 0;
  for (const TrajectoryRow& row : r.trajectory) {
    EXPECT_EQ(row.cmd_turn, row.t_s < 2.0 ? 0.0 : 1.0) << row.t_s;  // the script's, not the nav's
    if (row.t_s < 2.0) yaw_at_2 = row.yaw_deg;
  }
  EXPECT_NEAR(r.trajectory.front().yaw_deg, yaw_at_2, 3.0);
  EXPECT_GT(r.trajectory.back().yaw_deg - yaw_at_2, 30.0) << "a left turn in place for 2 s";
  s.drive.script = {{1.0, 1.0, 0.0}, {0.5, 0.0, 0.0}};  // not in time order
  EXPECT_THROW(check(s, true), std::invalid_argument);
}

// The navigator reads the camera's rotation and the heading through the attitude sensors: with
// them silent, the gyro is the camera's true mean rate and the heading the true yaw; with the
// defaults, the readings differ from the truth by the size their noise says.
TEST(Episode, TheNavigatorReadsTheGyroAndHeadingThroughTheAttitudeSensors) {
  Scenario s = load("open_plain", {"limits.max_time_s=6"});
  s.drive.mode = "script";
  s.drive.script = {{0.0, 0.6, 0.5}};  // a curve: rotation about the body's z axis
  struct Errors {
    std::vector<double> gyro, heading;  // |reading - truth| per frame after the first
    double true_rate = 0;               // the camera's last true rate
  };
  auto readings = [](const Scenario& sc) {
    Errors e;
    Episode ep(sc);
    Eigen::Isometry3d prev = ep.X_WC();
    double prev_t = ep.sensors().t_s;
    ep.decide(nav::Decision{});
    while (ep.advance()) {
      const nav::Frame& f = ep.sensors();
      const Eigen::AngleAxisd rot(prev.linear().transpose() * ep.X_WC().linear());
      const Eigen::Vector3d w = rot.axis() * rot.angle() / (f.t_s - prev_t);
      const Eigen::Vector3d g((*f.gyro_radps)[0], (*f.gyro_radps)[1], (*f.gyro_radps)[2]);
      e.gyro.push_back((g - w).norm());
      e.heading.push_back(
          std::abs(std::remainder(*f.heading_rad - ep.world().rover().yaw(), 2 * M_PI)));
      e.true_rate = w.norm();
      prev = ep.X_WC();
      prev_t = f.t_s;
      ep.decide(nav::Decision{});
    }
    return e;
  };
  Scenario silent = s;
  silent.rover.sensors = {0, 0, 0, 0};
  const Errors exact = readings(silent);
  ASSERT_GT(exact.gyro.size(), 30u);
  for (size_t i = 0; i < exact.gyro.size(); ++i) {
    ASSERT_LT(exact.gyro[i], 1e-9) << "frame " << i + 1;
    ASSERT_LT(exact.heading[i], 1e-12) << "frame " << i + 1;
  }
  EXPECT_GT(exact.true_rate, 0.1) << "the rover should be turning";
  const Errors noisy = readings(s);  // the defaults: about 1e-3 rad/s and 1 degree
  const double gyro_max = *std::max_element(noisy.gyro.begin(), noisy.gyro.end());
  EXPECT_GT(gyro_max, 1e-4);
  EXPECT_LT(gyro_max, 0.01);
  double sq = 0;
  for (double h : noisy.heading) sq += h * h;
  const double heading_rms_deg =
      std::sqrt(sq / static_cast<double>(noisy.heading.size())) * 180 / M_PI;
  EXPECT_GT(heading_rms_deg, 0.5);
  EXPECT_LT(heading_rms_deg, 2.0);
}

TEST(Episode, DrivingIntoARockWithAvoidanceOffIsACollisionWithThatRock) {
  // a threshold of 0 s and no exit trigger never trigger: the rover drives straight into the rock
  const Scenario s = load("rock_ahead", {"nav.avoid.ttc_threshold_s=0", "nav.avoid.exit_time_s=0",
                                         "nav.heading.enabled=false"});
  const EpisodeResult r = run_episode(s);
  EXPECT_EQ(r.outcome, "collision") << r.cause;
  EXPECT_EQ(r.collision_rock, 1);
  EXPECT_EQ(r.metrics.min_clearance_m, 0.0);
  EXPECT_NEAR(r.trajectory.back().x_m, -1.0 - 0.25 - 0.2, 0.15);  // nose at the rock's edge
}

TEST(Oracle, HandsTheBehavioursTheTrueFoeTtcAndObstaclesOfTheCamerasMotion) {
  // a corridor narrower than the rock, so that part of it lies outside
  const Scenario s = load("rock_ahead", {"nav.ground.corridor_half_width_m=0.05"});
  Episode ep(s, Renderer::Outputs::kGroundTruth);
  const Oracle oracle(s, ep.intrinsics(), ep.world());
  nav::Decision ahead;
  ahead.command = {1.0, 0.0};
  Eigen::Isometry3d prev = ep.X_WC();
  double prev_t = ep.sensors().t_s;
  for (int i = 0; i < 12; ++i) {  // up to speed, straight at the rock
    prev = ep.X_WC();
    prev_t = ep.sensors().t_s;
    ep.decide(ahead);
    ASSERT_TRUE(ep.advance());
  }
  const double dt = ep.sensors().t_s - prev_t;
  nav::GivenPerception g;
  oracle.perceive(ep.image(), prev, ep.X_WC(), dt, g);
  ASSERT_TRUE(g.foe.ok);
  const auto foe = foe_truth(ep.intrinsics(), prev, ep.X_WC());
  ASSERT_TRUE(foe);
  EXPECT_NEAR(g.foe.foe.x, foe->x(), 1e-3);
  EXPECT_NEAR(g.foe.foe.x, ep.intrinsics().cx, 20.0) << "driving straight: the FOE is ahead";
  // the grid: corners.min_distance_px apart, corners.border_px from the edges, sky left out
  const int step = static_cast<int>(s.nav.corners.min_distance_px), b = s.nav.corners.border_px;
  const size_t cells = static_cast<size_t>((352 - 2 * b + step - 1) / step) *
                       static_cast<size_t>((280 - 2 * b + step - 1) / step);
  EXPECT_LT(g.flow.size(), cells);
  EXPECT_GT(g.flow.size(), cells / 2);
  const cv::Mat ttc = ttc_truth(ep.intrinsics().rays(), ep.image(), prev, ep.X_WC(), dt);
  ASSERT_TRUE(s.nav.ground.enabled);
  const cv::Mat rays = ep.intrinsics().rays();
  int on_rock = 0, on_rock_outside = 0, expanding = 0;
  for (size_t i = 0; i < g.flow.size(); ++i) {
    const cv::Point2f to = g.flow[i].to;
    const int u = static_cast<int>(to.x), v = static_cast<int>(to.y);
    const uint16_t id = ep.image().instances.at<uint16_t>(v, u);
    // only the 0.3 m rock is a hazard, and only inside the rover's corridor
    const double x_m = rays.at<cv::Vec2f>(v, u)[0] * ep.image().depth_m.at<float>(v, u);
    const bool in_corridor = std::abs(x_m) < s.nav.ground.corridor_half_width_m;
    EXPECT_EQ(g.obstacle[i] != 0, id == 1 && in_corridor) << i << " x " << x_m;
    on_rock += id == 1;
    on_rock_outside += id == 1 && !in_corridor;
    ASSERT_TRUE(g.ttc[i].ok);
    const float truth = std::min(ttc.at<float>(v, u), static_cast<float>(s.nav.ttc.max_ttc_s));
    EXPECT_NEAR(g.ttc[i].seconds, truth, 1e-3 * truth) << i;
    const cv::Point2f radial = to - g.foe.foe, motion = to - g.flow[i].from;
    expanding += radial.dot(motion) > 0;
  }
  EXPECT_GE(on_rock, 5) << "the rock ahead is in view";
  EXPECT_GT(on_rock_outside, 0) << "the rock reaches out of the corridor";
  EXPECT_GT(expanding, 0.9 * static_cast<double>(g.flow.size())) << "forward motion";
}

TEST(Oracle, TheSameBehavioursOnTheTruthAvoidTheRockAndStillObeyTheirThreshold) {
  const EpisodeResult r = run_episode(load("rock_ahead", {"nav.perception=oracle"}));
  EXPECT_EQ(r.outcome, "success") << r.cause;
  EXPECT_GE(r.metrics.avoidance_manoeuvres, 1);
  // the oracle changes what the behaviours see, not what they do: with a 0 s threshold and no
  // exit trigger nothing triggers, and the rover drives into the rock
  const EpisodeResult blind =
      run_episode(load("rock_ahead", {"nav.perception=oracle", "nav.avoid.ttc_threshold_s=0",
                                      "nav.avoid.exit_time_s=0", "nav.heading.enabled=false"}));
  EXPECT_EQ(blind.outcome, "collision") << blind.cause;
  Scenario s = load("target_rock", {"nav.perception=oracle"});
  EXPECT_THROW(check(s, true), std::invalid_argument) << "the oracle tracks no target";
  s = load("open_plain", {"nav.perception=oracle", "drive.mode=python", "drive.python=m:f"});
  EXPECT_THROW(check(s, true), std::invalid_argument) << "a Python driver uses no navigator";
}

TEST(Episode, AnInclineAtTheTipLimitEndsAsTippedNotAsACrash) {
  const Scenario s = load("slope_10deg", {"world.terrain.slope_deg=41", "limits.max_time_s=30"});
  const EpisodeResult r = run_episode(s);
  EXPECT_EQ(r.outcome, "tipped") << r.cause;
  EXPECT_LT(r.end_time_s, 5.0);
}

TEST(Episode, ATargetOutsideTheFirstFrameIsLost) {
  Scenario s = load("target_rock");
  s.world.rocks.explicit_rocks[0].y_m = 6.0;  // far to the left of the view
  const EpisodeResult r = run_episode(s);
  EXPECT_EQ(r.outcome, "target_lost");
}

TEST(Episode, AnEpisodeScenarioNeedsAGoalAndKnownExpectations) {
  Scenario s = load("open_plain");
  s.goal.kind.clear();
  try {
    check(s, true);
    FAIL() << "a missing goal.kind must be rejected";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("goal.kind is required"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(check(s, false));  // `world` and `render` need no goal
  s = load("open_plain");
  s.expect.outcome = "success|crashed";
  EXPECT_THROW(check(s, true), std::invalid_argument);
  s = load("open_plain");
  s.goal.kind = "target";
  s.goal.target_rock = 3;  // open_plain has no rocks
  EXPECT_THROW(check(s, true), std::invalid_argument);
  s = load("open_plain");  // a baseline's seeds must contain the gate's
  s.expect.seeds = "0..9";
  s.expect.baseline_seeds = "0..99";
  EXPECT_NO_THROW(check(s, true));
  EXPECT_EQ(baseline_seeds(s.expect).size(), 100u);
  s.expect.baseline_seeds = "5..99";
  EXPECT_THROW(check(s, true), std::invalid_argument);
}

TEST(Episode, AWorldTooBigForItsMemoryLimitIsRefusedWithTheNumbers) {
  Scenario s = load("open_plain");
  EXPECT_LT(estimated_memory_mb(s), 500);  // 20 m at 0.1 m: 40 000 cells
  s.world.terrain.size_m = 500;            // 25 million cells: ~8 GB
  try {
    check(s, true);
    FAIL() << "a 500 m terrain at 0.1 m must be refused under 4096 MB";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("25.0 million height cells"), std::string::npos) << what;
    EXPECT_NE(what.find("limits.memory_mb = 4096"), std::string::npos) << what;
  }
  s.limits.memory_mb = 16000;
  EXPECT_NO_THROW(check(s, true));
}

TEST(Episode, FootprintGapIsTheDistanceFromTheRectangleToTheRockEdge) {
  RoverParams r;  // 0.40 long, 0.28 gauge + 0.05 track: half width 0.165
  Rock rock;
  rock.diameter_m = 0.2;
  rock.base = Eigen::Vector3d(1.0, 0, 0);
  const Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  EXPECT_NEAR(footprint_gap(X, r, rock), 1.0 - 0.2 - 0.1, 1e-12);
  rock.base = Eigen::Vector3d(0, -0.5, 0);
  EXPECT_NEAR(footprint_gap(X, r, rock), 0.5 - 0.165 - 0.1, 1e-12);
  rock.base = Eigen::Vector3d(0.1, 0.1, 0);
  EXPECT_LT(footprint_gap(X, r, rock), 0.0);
}

}  // namespace
}  // namespace roverloop::sim
