#include "sim/world.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_scenarios.h"

namespace roverloop::sim {
namespace {

using testing_scenarios::flat;

void run(World& w, double l, double r, double seconds) {
  const int n = static_cast<int>(std::lround(seconds / w.dt()));
  for (int i = 0; i < n; ++i) {
    w.set_tracks(l, r);
    w.step();
  }
}

TEST(Rover, StraightOnFlatGroundReachesTheCommandedSpeed) {
  World w(flat());
  run(w, 0.15, 0.15, 2.0);
  const double x0 = w.rover().X_WB.translation().x();
  run(w, 0.15, 0.15, 5.0);
  const double v = (w.rover().X_WB.translation().x() - x0) / 5.0;
  EXPECT_NEAR(v, 0.15, 0.05 * 0.15);
  EXPECT_NEAR(w.rover().X_WB.translation().y(), 0.0, 0.01);
  EXPECT_NEAR(w.rover().odo_left_m, 0.15 * 7 - 0.5 * 0.15 * 0.15 / 0.5, 1e-3);  // ramp at 0.5 m/s^2
  EXPECT_EQ(w.rover().ground_contacts, 10);
}

// chi of the skid-steer relation omega = (v_R - v_L) / (chi B), turning in place
double measured_chi(double v) {
  World w(flat());
  run(w, -v, v, 3.0);
  const double omega = w.rover().omega_W.z();
  return (2 * v) / (omega * w.scenario().rover.gauge_m);
}

TEST(Rover, TurningInPlaceFollowsTheSkidSteerRelation) {
  const double chi = measured_chi(0.1);
  EXPECT_GE(chi, 1.2);  // docs/domain.md section 5: chi ~1.2-2 on firm soil
  EXPECT_LE(chi, 2.0);
  World w(flat());
  run(w, -0.1, 0.1, 3.0);
  EXPECT_LT(w.rover().v_W.head<2>().norm(), 0.01);  // in place
  EXPECT_GT(w.rover().yaw_rate_radps, 0.0);         // left turn is counter-clockwise
}

TEST(Rover, ATurnWhileDrivingDescribesTheExpectedArc) {
  const double chi = measured_chi(0.05);
  World w(flat());
  const double vl = 0.10, vr = 0.20;
  run(w, vl, vr, 3.0);
  const double v = w.rover().v_W.head<2>().norm(), omega = w.rover().omega_W.z();
  const double predicted = 0.5 * (vl + vr) * chi * w.scenario().rover.gauge_m / (vr - vl);
  EXPECT_NEAR(v / omega, predicted, 0.15 * predicted);
  EXPECT_NEAR(v, 0.5 * (vl + vr), 0.1 * 0.15);
}

double uphill_progress(double slope_deg) {
  WorldScenario s = flat();
  s.world.terrain.slope_deg = slope_deg;
  World w(s);
  const Eigen::Vector3d p0 = w.rover().X_WB.translation();
  run(w, 0.2, 0.2, 10.0);
  return w.rover().X_WB.translation().x() - p0.x();
}

TEST(Rover, ClimbsFifteenDegreesAndFailsPastItsTractionLimit) {
  EXPECT_GT(uphill_progress(15.0), 0.7 * 0.2 * 10.0 * std::cos(15 * M_PI / 180));
  // tan(40 deg) = 0.84 > the soil's friction 0.70: the rover slips back or stalls
  EXPECT_LT(uphill_progress(40.0), 0.1);
}

TEST(World, ARockAheadIsHitAndReportedByItsId) {
  WorldScenario s = flat();
  s.world.rocks.explicit_rocks = {{-5.0 + 1.5, 0.0, 0.4, 0.25, false}};
  World w(s);
  int hits = 0;
  for (int i = 0; i < 240 * 15 && hits == 0; ++i) {
    w.set_tracks(0.2, 0.2);
    w.step();
    for (const ContactEvent& c : w.contacts()) {
      EXPECT_EQ(c.rock_id, 1);
      EXPECT_NEAR(c.position.x(), -5.0 + 1.5 - 0.2, 0.15);
      ++hits;
    }
  }
  EXPECT_GT(hits, 0);
}

TEST(World, DrivingThroughAClearGapReportsNoContact) {
  WorldScenario s = flat();
  s.world.rocks.explicit_rocks = {{-3.0, 0.45, 0.4, 0.25, false}, {-3.0, -0.45, 0.4, 0.25, true}};
  World w(s);
  for (int i = 0; i < 240 * 25; ++i) {
    w.set_tracks(0.2, 0.2);
    w.step();
    ASSERT_TRUE(w.contacts().empty()) << "t = " << w.time_s();
  }
  EXPECT_GT(w.rover().X_WB.translation().x(), -1.0);  // it went through
}

TEST(World, SameScenarioAndSeedGiveABitIdenticalTrajectory) {
  WorldScenario s;
  s.seed = 7;
  s.world.rocks.k = 0.08;
  s.rover.start.x_m = -8;
  World a(s), b(s);
  for (int i = 0; i < 240 * 60; ++i) {
    // a varying command: straight, arcs, turns in place
    const double t = i / 240.0;
    const double l = 0.2 * std::sin(0.3 * t), r = 0.2 * std::cos(0.2 * t);
    a.set_tracks(l, r);
    b.set_tracks(l, r);
    a.step();
    b.step();
    ASSERT_EQ(a.rover().X_WB.matrix(), b.rover().X_WB.matrix()) << "tick " << i;
  }
  EXPECT_GT((a.rover().X_WB.translation() - Eigen::Vector3d(-8, 0, 0)).head<2>().norm(), 0.5);
}

}  // namespace
}  // namespace roverloop::sim

namespace roverloop::sim {
namespace {

// Drives both tracks at `v` until `seconds` have passed; returns the first time the rover was
// stuck (-1: never) and, in `before`, whether it was ever stuck before x_m passed `x_stop`.
double first_stuck_s(World& w, double v, double seconds, double x_stop, bool& before) {
  before = false;
  const int n = static_cast<int>(std::lround(seconds / w.dt()));
  for (int i = 0; i < n; ++i) {
    w.set_tracks(v, v);
    w.step();
    if (!w.rover().stuck) continue;
    before = w.rover().X_WB.translation().x() < x_stop;
    return w.time_s();
  }
  return -1;
}

TEST(Rover, PressedAgainstAnImmovableWallIsStuckAfterTheStuckTime) {
  WorldScenario s = flat();
  s.rover.stuck_time_s = 2.0;
  // a boulder 1.5 m wide and 0.6 m tall (rocks are static bodies), its face ~0.55 m ahead
  s.world.rocks.explicit_rocks = {{-5.0 + 1.5, 0.0, 1.5, 0.6, true}};
  World w(s);
  bool early = false;
  const double t = first_stuck_s(w, 0.2, 12.0, -4.3, early);
  EXPECT_FALSE(early) << "stuck while still driving freely";
  ASSERT_GT(t, 0) << "never stuck against the wall";
  // free driving to the wall takes ~2.8 s; stuck is declared a stuck_time_s of no progress later
  EXPECT_GT(t, 2.8 + s.rover.stuck_time_s);
  EXPECT_LT(t, 8.0);
  run(w, 0.2, 0.2, 2.0);  // still pushing: still stuck
  EXPECT_TRUE(w.rover().stuck);
  run(w, 0.0, 0.0, 0.1);  // no command: not stuck
  EXPECT_FALSE(w.rover().stuck);
}

TEST(Rover, HighCentredOnARockBetweenItsTracksIsStuck) {
  WorldScenario s = flat();
  s.rover.stuck_time_s = 2.0;
  // a round rock narrower than the gap between the tracks and taller than the belly clearance
  s.world.rocks.explicit_rocks = {{-5.0 + 0.8, 0.0, 0.2, 0.14, false}};
  World w(s);
  bool early = false;
  const double t = first_stuck_s(w, 0.2, 10.0, -4.6, early);
  EXPECT_FALSE(early);
  ASSERT_GT(t, 0) << "never stuck on the rock";
  EXPECT_LT(t, 2.5 + s.rover.stuck_time_s + 1.0);
  // the belly rests on the rock: tracks have lost the ground, the rover does not roll
  EXPECT_LT(w.rover().ground_contacts, 2 * s.rover.contacts_per_track);
  EXPECT_FALSE(w.rover().tipped);
  EXPECT_LT(w.rover().X_WB.translation().x(), -5.0 + 0.8);  // did not get over it
}

TEST(Rover, DrivingAcrossASlopeRollsItOverWhereStandingDoesNot) {
  // a tall chassis (the centre of mass 0.23 m up) across a 24-degree rough slope that rises to
  // its left: at rest it stands (static roll-over at ~36 deg); driving over the bumps rolls it
  WorldScenario s = flat();
  s.world.terrain.size_m = 30;
  s.world.terrain.slope_deg = 24;
  s.world.terrain.slope_azimuth_deg = 90;
  s.world.terrain.rms_slope_deg = 3;
  s.rover.body_height_m = 0.3;
  s.rover.traction.lateral_friction = 1.2;  // grips instead of sliding down
  auto tipped_after = [&](double v) {
    World w(s);
    EXPECT_FALSE(w.rover().tipped) << "tipped while settling";
    EXPECT_LT(w.rover().tilt_deg, s.rover.tip_limit_deg - 10);
    const int n = static_cast<int>(std::lround(15.0 / w.dt()));
    for (int i = 0; i < n; ++i) {
      w.set_tracks(v, v);
      w.step();
      if (w.rover().tipped) {
        EXPECT_GT(w.rover().tilt_deg, s.rover.tip_limit_deg);
        return w.time_s();
      }
    }
    return -1.0;
  };
  const double t = tipped_after(0.2);
  EXPECT_GT(t, 1.0) << "it must roll while driving, not at the start";
  EXPECT_LT(tipped_after(0.0), 0.0) << "standing still, it must not roll";
}

TEST(World, ARoverStartedOverABumpRestsInsteadOfBeingLaunched) {
  // this terrain has a 13 cm bump under the start footprint: placed by the centre's height alone
  // the chassis started inside the ground and Bullet threw it (tilt 53 deg at t = 0)
  WorldScenario s;
  s.seed = 17;
  s.world.rocks.random = false;
  s.rover.start.x_m = -5;
  s.physics.settle_s = 0;
  World w(s);
  const double z0 = w.rover().X_WB.translation().z();
  double z_max = z0;
  for (int i = 0; i < 240; ++i) {
    w.set_tracks(0, 0);
    w.step();
    z_max = std::max(z_max, w.rover().X_WB.translation().z());
  }
  EXPECT_LT(w.rover().tilt_deg, 15.0);
  EXPECT_LT(z_max - z0, 0.01) << "the rover rose: it was launched";
  EXPECT_GE(w.rover().ground_contacts, 4);
}

}  // namespace
}  // namespace roverloop::sim
