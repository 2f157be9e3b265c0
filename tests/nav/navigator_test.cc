#include "nav/navigator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <opencv2/imgproc.hpp>

#include "tools/perception_log.h"
#include "tools/synthetic.h"

// count every allocation of this test binary, to prove a warm navigator allocates nothing
// (malloc/free behind new/delete: GCC cannot see that they pair, hence the pragma)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace roverloop::nav {
namespace {

std::vector<cv::Mat> render(const synth::SceneRenderer& r, int n) {
  std::vector<cv::Mat> f;
  for (int i = 0; i < n; ++i) f.push_back(r.render(i));
  return f;
}

synth::Scene looming(double z_m, double vz_m_per_frame) {
  synth::Scene s;
  s.velocity_m_per_frame = {0, 0, vz_m_per_frame};
  s.planes.push_back({z_m, {}, 120.0, 4});
  return s;
}

bool finite(const Decision& d) {
  return std::isfinite(d.command.forward) && std::isfinite(d.command.turn) &&
         d.command.forward >= 0 && d.command.forward <= 1 && std::fabs(d.command.turn) <= 1;
}

TEST(Navigator, LoomingPlaneTtcWithinTenPercent) {
  const synth::Scene s = looming(3.0, 0.05);
  const synth::SceneRenderer r(s);
  NavParams p;
  p.avoid.ttc_threshold_s = 0.0;  // only measure
  Navigator nav(p);
  int checked = 0;
  for (int i = 0; i < 30; ++i) {
    const Decision& d =
        nav.step({r.render(i), i / s.fps, std::nullopt, std::nullopt, std::nullopt});
    if (i < 2) continue;
    // median feature TTC against Z / Vz
    std::vector<float> t;
    for (const FeatureTtc& f : d.flow_ttc)
      if (f.ok) t.push_back(f.seconds);
    ASSERT_GT(t.size(), 50u) << i;
    std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
    EXPECT_NEAR(t[t.size() / 2], r.ttc_s(0, i), 0.1 * r.ttc_s(0, i)) << "frame " << i;
    for (const ClusterInfo& c : d.clusters)
      if (c.ttc.ok) {
        EXPECT_NEAR(c.ttc.value_s, r.ttc_s(0, i), 0.1 * r.ttc_s(0, i)) << i;
      }
    ++checked;
  }
  EXPECT_EQ(checked, 28);
}

TEST(Ttc, ALongerBaselineGivesTheTtcNowAndOneFrameBackIsThePapers) {
  // a static point 0.4 m right and 0.1 m below the axis, the camera closing at 0.05 m a frame
  const double f = 377.5, v = 0.05, dt = 1.0 / 7.0;
  const cv::Point2f foe(175.5f, 139.5f);
  auto at = [&](double z) { return foe + cv::Point2f(f * 0.4 / z, f * 0.1 / z); };
  const double z_now = 1.5;
  FoeResult r;
  r.ok = r.expanding = true;
  r.foe = foe;
  const TtcParams p;
  const std::vector<FlowVector> flow = {{at(z_now + v), at(z_now)}};
  std::vector<FeatureTtc> one, four, paper;
  feature_ttc(flow, {at(z_now + v)}, {dt}, r, dt, p, one);
  feature_ttc(flow, {at(z_now + 4 * v)}, {4 * dt}, r, dt, p, four);
  feature_ttc(flow, r, dt, p, paper);
  const double truth = z_now / v * dt;  // seconds
  ASSERT_TRUE(one[0].ok && four[0].ok && paper[0].ok);
  EXPECT_NEAR(four[0].seconds, truth, 1e-4 * truth);
  EXPECT_NEAR(four[0].frames, truth / dt, 1e-4 * truth / dt);
  EXPECT_NEAR(one[0].seconds, paper[0].seconds, 1e-6 * truth);
  // a point that came towards the FOE is an outlier, and no baseline gives no TTC
  feature_ttc(flow, {at(z_now - v)}, {dt}, r, dt, p, one);
  EXPECT_FALSE(one[0].ok);
  feature_ttc(flow, {at(z_now + v)}, {0.0}, r, dt, p, one);
  EXPECT_FALSE(one[0].ok);
}

// The median relative TTC error of a navigator's features on a far looming plane, whose
// frame-to-frame flow is a fraction of a pixel.
double far_ttc_error(int baseline_frames) {
  const synth::Scene s = looming(8.0, 0.02);
  const synth::SceneRenderer r(s);
  NavParams p;
  p.avoid.ttc_threshold_s = 0.0;  // only measure
  p.ttc.baseline_frames = baseline_frames;
  Navigator nav(p);
  std::vector<double> e;
  for (int i = 0; i < 24; ++i) {
    const Decision& d =
        nav.step({r.render(i), i / s.fps, std::nullopt, std::nullopt, std::nullopt});
    if (i < 8) continue;
    for (const FeatureTtc& f : d.flow_ttc)
      if (f.ok) e.push_back(std::abs(f.seconds / r.ttc_s(0, i) - 1.0));
  }
  EXPECT_GT(e.size(), 1000u);
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  return e[e.size() / 2];
}

TEST(Navigator, AFiveFrameTtcBaselineCutsTheErrorOfFarFeatures) {
  const double one = far_ttc_error(1), five = far_ttc_error(5);
  EXPECT_LT(five, 0.5 * one) << "one frame " << one << ", five " << five;
  EXPECT_LT(five, 0.1);
}

int first_avoid_turn(int side, int* first_frame) {
  const synth::SceneRenderer r(synth::rock_on_left_scene(side));
  Navigator nav(NavParams{});
  for (int i = 0; i < 45; ++i) {
    const Decision& d = nav.step({r.render(i), i / 7.0, std::nullopt, std::nullopt, std::nullopt});
    EXPECT_TRUE(finite(d));
    if (d.behaviour == Behaviour::kAvoid) {
      *first_frame = i;
      // the triggering cluster is the rock: its TTC is under the threshold, and so is the truth
      EXPECT_GE(d.avoid.trigger, 0);
      EXPECT_LT(r.ttc_s(1, i), NavParams{}.avoid.ttc_threshold_s * 1.3);
      return d.command.turn > 0 ? 1 : d.command.turn < 0 ? -1 : 0;
    }
  }
  return 0;
}

TEST(Navigator, ObstacleOnTheLeftTurnsRight) {
  int frame = -1;
  EXPECT_EQ(first_avoid_turn(-1, &frame), -1);
  EXPECT_GT(frame, 10);  // not while the rock is still far
}

TEST(Navigator, ObstacleOnTheRightTurnsLeft) {
  int frame = -1;
  EXPECT_EQ(first_avoid_turn(+1, &frame), +1);
  EXPECT_GT(frame, 10);
}

TEST(Navigator, TracksATargetAndStopsWhenItIsNear) {
  const synth::Scene s = looming(3.0, 0.05);
  const synth::SceneRenderer r(s);
  NavParams p;
  p.avoid.ttc_threshold_s = 0.0;  // tracking alone
  Navigator nav(p);
  const cv::Point2d p0(205, 150);
  nav.set_target(cv::Point2f(p0));
  int stop_frame = -1;
  for (int i = 0; i < 60; ++i) {
    const Decision& d =
        nav.step({r.render(i), i / s.fps, std::nullopt, std::nullopt, std::nullopt});
    ASSERT_TRUE(d.target.designated);
    ASSERT_FALSE(d.target.lost) << i;
    // the target's true image position expands away from the principal point
    const double z = s.planes[0].z_m - s.velocity_m_per_frame.z * i;
    const cv::Point2d truth = s.c + (p0 - s.c) * (s.planes[0].z_m / z);
    // frame-to-frame LK drifts as the target's patch grows: 1 px plus 6 % of its image motion
    EXPECT_LT(cv::norm(cv::Point2d(d.target.position) - truth), 1.0 + 0.06 * cv::norm(truth - p0))
        << i;
    if (i > 0 && d.behaviour != Behaviour::kStop) {
      EXPECT_EQ(d.behaviour, Behaviour::kTrack);
      // offset 29.5 px from the FOE, outside the 20 px window: turn right towards it
      EXPECT_LT(d.command.turn, 0.0) << i;
    }
    if (d.behaviour == Behaviour::kStop) {
      stop_frame = i;
      EXPECT_TRUE(d.target.reached);
      EXPECT_EQ(d.command.forward, 0.0);
      break;
    }
  }
  // true TTC crosses the 3 s threshold at frame 39; confirmation takes 2 frames
  ASSERT_GT(stop_frame, 0);
  EXPECT_NEAR(r.ttc_s(0, stop_frame), p.target.stop_ttc_s, 0.5);
}

TEST(Navigator, TargetLeavingTheImageIsLost) {
  synth::Scene s = looming(3.0, 0.05);
  s.velocity_m_per_frame = {0.04, 0, 0.01};  // sideways: the target slides out on the left
  const synth::SceneRenderer r(s);
  Navigator nav(NavParams{});
  nav.set_target({30, 140});
  bool lost = false;
  for (int i = 0; i < 20 && !lost; ++i) {
    const Decision& d =
        nav.step({r.render(i), i / s.fps, std::nullopt, std::nullopt, std::nullopt});
    lost = d.target.lost;
    if (lost) {
      EXPECT_EQ(d.behaviour, Behaviour::kStop);
      EXPECT_STREQ(d.reason, "target lost");
    }
  }
  EXPECT_TRUE(lost);
}

TEST(Navigator, DegenerateFramesGiveADecisionWithAReason) {
  Navigator nav(NavParams{});
  cv::Mat dot(280, 352, CV_8U, cv::Scalar(0));
  cv::circle(dot, {100, 100}, 2, cv::Scalar(255), cv::FILLED);
  const cv::Mat tex = synth::texture({352, 280}, 8);
  const std::vector<cv::Mat> frames = {cv::Mat(280, 352, CV_8U, cv::Scalar(0)),
                                       cv::Mat(280, 352, CV_8U, cv::Scalar(0)),
                                       cv::Mat(280, 352, CV_8U, cv::Scalar(90)),
                                       cv::Mat(280, 352, CV_8U, cv::Scalar(90)),
                                       dot,
                                       dot,
                                       tex,
                                       tex,
                                       tex,                                       // no motion
                                       cv::Mat(100, 120, CV_8U, cv::Scalar(7))};  // another size
  for (size_t i = 0; i < frames.size(); ++i) {
    const Decision& d = nav.step({frames[i], 0.1 * i, std::nullopt, std::nullopt, std::nullopt});
    EXPECT_TRUE(finite(d)) << i;
    EXPECT_GT(std::strlen(d.reason), 0u) << i;
    EXPECT_EQ(d.behaviour, Behaviour::kCruise) << i;
    EXPECT_FALSE(d.foe.ok) << i;
    for (const ClusterInfo& c : d.clusters) EXPECT_FALSE(c.ttc.ok);
  }
  // a repeated timestamp gives no TTC in seconds rather than a division by zero
  const Decision& d = nav.step(
      {cv::Mat(100, 120, CV_8U, cv::Scalar(7)), 0.9, std::nullopt, std::nullopt, std::nullopt});
  EXPECT_TRUE(finite(d));
}

TEST(Navigator, SameInputGivesIdenticalPerception) {
  const synth::SceneRenderer r(synth::rock_on_left_scene(-1));
  const auto frames = render(r, 30);
  std::string a, b;
  for (std::string* out : {&a, &b}) {
    Navigator nav(NavParams{});
    for (size_t i = 0; i < frames.size(); ++i)
      *out +=
          perception_json(nav.step({frames[i], i / 7.0, std::nullopt, std::nullopt, std::nullopt}))
              .dump() +
          "\n";
  }
  EXPECT_EQ(a, b);
  EXPECT_GT(a.size(), 10000u);
}

TEST(Navigator, AWarmNavigatorAllocatesNothing) {
  const synth::SceneRenderer r(synth::rock_on_left_scene(-1));
  const auto frames = render(r, 30);
  Navigator nav(NavParams{});
  nav.set_target({200, 140});
  for (int i = 0; i < 3; ++i)
    nav.step({frames[i], i / 7.0, std::nullopt, std::nullopt, std::nullopt});
  const long before = g_allocations.load();
  for (int i = 3; i < 30; ++i)
    nav.step({frames[i], i / 7.0, std::nullopt, std::nullopt, std::nullopt});
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(Navigator, AWarmRobustNavigatorWithGyroHeadingAndOdometryAllocatesNothing) {
  const synth::SceneRenderer r(synth::rock_on_left_scene(-1));
  const auto frames = render(r, 30);
  for (int baseline : {1, 5}) {
    NavParams p;
    ASSERT_TRUE(nav_preset("robust", p));
    p.ttc.baseline_frames = baseline;
    Navigator nav(p);
    auto frame = [&](int i) { return Frame{frames[i], i / 7.0, cv::Vec3d(0, 0.01, 0), 0.05, 0.2}; };
    for (int i = 0; i < 3; ++i) nav.step(frame(i));
    const long before = g_allocations.load();
    for (int i = 3; i < 30; ++i) {
      const Decision& d = nav.step(frame(i));
      EXPECT_EQ(d.flow_place.size(), d.flow.size());
      EXPECT_DOUBLE_EQ(d.speed_mps,
                       std::hypot(0.2, 0.01 * std::cos(12 * M_PI / 180) * p.camera.lever_m));
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << "TTC baseline " << baseline;
  }
}

// Warmed on frames with nothing to track, the navigator allocates nothing when texture appears
// either: every buffer is reserved at its largest size up front, not grown by the frames seen.
TEST(Navigator, AWarmRobustNavigatorAllocatesNothingWhenTextureAppears) {
  const synth::SceneRenderer r(synth::rock_on_left_scene(-1));
  const auto frames = render(r, 30);
  NavParams p;
  ASSERT_TRUE(nav_preset("robust", p));
  Navigator nav(p);
  const cv::Mat blank(frames[0].size(), CV_8UC1, cv::Scalar(128));
  auto frame = [&](const cv::Mat& g, int i) {
    return Frame{g, i / 7.0, cv::Vec3d(0, 0.01, 0), 0.05, 0.2};
  };
  for (int i = 0; i < 3; ++i) nav.step(frame(blank, i));
  const long before = g_allocations.load();
  size_t most = 0;
  for (int i = 3; i < 30; ++i) most = std::max(most, nav.step(frame(frames[i], i)).flow.size());
  EXPECT_GT(most, 50u) << "the texture was tracked";
  EXPECT_EQ(g_allocations.load() - before, 0);
}

// The robust preset fills the feature set back to its cap on every frame that lost a track; the
// paper's tops it up only when fewer than 70 % of its 150 are left, so it runs short in between.
TEST(Navigator, TheRobustPresetTopsTheFeaturesUpOnEveryFrameThatLostOne) {
  // a textured plane coming closer: its features stream out over the image's edges
  const synth::SceneRenderer r(looming(3.0, 0.06));
  const auto frames = render(r, 30);
  NavParams robust;
  ASSERT_TRUE(nav_preset("robust", robust));
  ASSERT_EQ(robust.corners.max_corners, 200);
  for (const NavParams& p : {robust, NavParams{}}) {
    Navigator nav(p);
    const size_t max = static_cast<size_t>(p.corners.max_corners);
    int short_frames = 0, short_without_top_up = 0;
    for (int i = 0; i < 30; ++i) {
      const Decision& d = nav.step({frames[i], i / 7.0, cv::Vec3d(0, 0, 0), 0.0, 0.2});
      EXPECT_LE(d.flow.size() + static_cast<size_t>(d.new_corners), max) << p.preset;
      if (i == 0 || d.flow.size() >= max) continue;
      ++short_frames;
      short_without_top_up += d.new_corners == 0;
    }
    ASSERT_GT(short_frames, 5) << p.preset;
    if (p.preset == "robust")
      EXPECT_EQ(short_without_top_up, 0);
    else
      EXPECT_GT(short_without_top_up, 0);
  }
}

// Frames of a camera yawing about its own y axis (down) by `rad_per_frame`, over a far textured
// view: pure rotation, no translation, so all flow is rotational.
std::vector<cv::Mat> yawing(double rad_per_frame, int n) {
  const cv::Mat tex = synth::texture({900, 600}, 3);
  const double f = 377.0;
  const cv::Matx33d K(f, 0, 175.5, 0, f, 139.5, 0, 0, 1);
  const cv::Matx33d K_tex(f, 0, 449.5, 0, f, 299.5, 0, 0, 1);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < n; ++i) {
    const double a = rad_per_frame * i;
    const cv::Matx33d R(std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a));
    cv::Mat frame;  // each pixel's ray, turned into the texture camera's frame
    cv::warpPerspective(tex, frame, cv::Mat(K_tex * R * K.inv()), {352, 280},
                        cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
    frames.push_back(frame);
  }
  return frames;
}

double median_flow_px(const Decision& d) {
  std::vector<double> n;
  for (const FlowVector& f : d.flow) n.push_back(cv::norm(f.to - f.from));
  if (n.empty()) return -1;
  std::nth_element(n.begin(), n.begin() + n.size() / 2, n.end());
  return n[n.size() / 2];
}

TEST(Navigator, TheGyroDerotatesFlowToZeroUnderPureRotation) {
  const double rad = 0.01, fps = 7.0;  // ~3.8 px of flow a frame
  const auto frames = yawing(rad, 8);
  NavParams p;
  p.avoid.ttc_threshold_s = 0.0;  // only measure
  p.derotate.enabled = true;      // the defaults are this camera's intrinsics
  Navigator with(p);
  p.derotate.enabled = false;
  Navigator without(p);
  const std::optional<cv::Vec3d> gyro = cv::Vec3d(0, rad * fps, 0);  // about camera y (down)
  for (int i = 0; i < 8; ++i) {
    const Decision& a = with.step({frames[i], i / fps, gyro, std::nullopt, std::nullopt});
    const Decision& b = without.step({frames[i], i / fps, gyro, std::nullopt, std::nullopt});
    if (i == 0) continue;
    ASSERT_GT(a.flow.size(), 50u);
    EXPECT_NEAR(median_flow_px(b), 377.0 * rad, 0.5) << "frame " << i;
    EXPECT_LT(median_flow_px(a), 0.2) << "frame " << i;
    EXPECT_EQ(a.foe.status, FoeStatus::kNoMotion) << "nothing is left to point at an FOE";
  }
}

TEST(Navigator, HeadingHoldSteersTheShortWayBackToTheGoalHeading) {
  const synth::SceneRenderer r(looming(3.0, 0.01));  // a far wall: TTC ~40 s, no threat
  NavParams p;
  p.heading.enabled = true;
  p.heading.goal_deg = -170;
  p.heading.gain_per_rad = 1.5;
  p.heading.max_turn = 0.5;
  p.heading.deadband_deg = 3;
  Navigator nav(p);
  const double goal = -170 * M_PI / 180;
  struct Case {
    double heading_rad, turn;
  } cases[] = {
      {goal + 0.2, -0.3},  // left of the goal (counter-clockwise): turn right
      {goal - 0.1, 0.15},  // right of it: turn left
      {goal + 1.0, -0.5},  // far off: the turn limit
      {goal + 0.02, 0.0},  // inside the dead band
      {M_PI - 0.05, 0.0},  // +177 deg: 13 deg from -170 the short way, across +-180 deg
  };
  cases[4].turn = 1.5 * (goal + 2 * M_PI - cases[4].heading_rad);  // left, not 347 deg right
  ASSERT_GT(cases[4].turn, 0.0);
  EXPECT_EQ(nav.step({r.render(0), 0.0, std::nullopt, goal + 0.2, std::nullopt}).behaviour,
            Behaviour::kCruise);  // the first frame has no flow yet
  int i = 1;
  for (const Case& c : cases) {
    const Decision& d = nav.step({r.render(i), i / 7.0, std::nullopt, c.heading_rad, std::nullopt});
    ++i;
    EXPECT_EQ(d.behaviour, Behaviour::kHeading) << d.reason;
    EXPECT_NEAR(d.command.turn, c.turn, 1e-9) << "heading " << c.heading_rad;
    EXPECT_EQ(d.command.forward, p.cruise_forward);
  }
}

// Given perception: a block of obstacle features in columns [x_lo, x_hi) closing in at
// rock_ttc_s, ground features elsewhere far away; the FOE at column 176.
GivenPerception given_rock(float rock_ttc_s, int x_lo, int x_hi) {
  GivenPerception g;
  g.foe.foe = {176.f, 100.f};
  g.foe.ok = true;
  g.foe.status = FoeStatus::kOk;
  for (int y = 40; y < 240; y += 20)
    for (int x = 20; x < 340; x += 20) {
      const bool rock = x >= x_lo && x < x_hi && y > 100 && y < 200;
      const cv::Point2f to(static_cast<float>(x), static_cast<float>(y));
      g.flow.push_back({to - 0.02f * (to - g.foe.foe), to});
      FeatureTtc t;
      t.seconds = rock ? rock_ttc_s : 60.f;
      t.frames = t.seconds * 7;
      t.ok = true;
      g.ttc.push_back(t);
      g.obstacle.push_back(rock ? 1 : 0);
    }
  return g;
}

// Left of the FOE, the rock's block.
GivenPerception given_rock_on_left(float rock_ttc_s) { return given_rock(rock_ttc_s, 0, 140); }

TEST(Navigator, GivenPerceptionStandsForItsOwnAndTurnsAwayFromTheRockItNames) {
  for (const char* preset : {"paper", "robust"}) {
    NavParams p;
    ASSERT_TRUE(nav_preset(preset, p));
    p.perception = "oracle";
    Navigator nav(p);
    const cv::Mat blank(280, 352, CV_8UC1, cv::Scalar(90));  // nothing to see in the image
    const GivenPerception near = given_rock_on_left(1.0f), far = given_rock_on_left(50.f);
    Frame f{blank, 0.0, cv::Vec3d(0, 0, 0), 0.0, 0.1};
    f.given = &far;
    const Decision& d0 = nav.step(f);
    EXPECT_EQ(d0.flow.size(), far.flow.size()) << preset;
    EXPECT_EQ(d0.foe.foe, far.foe.foe) << preset;
    EXPECT_NE(d0.behaviour, Behaviour::kAvoid) << preset;
    int turn = 0;
    for (int i = 1; i < 4 && turn == 0; ++i) {  // the robust preset confirms over two frames
      f.t_s = i / 7.0;
      f.given = &near;
      const Decision& d = nav.step(f);
      EXPECT_EQ(d.corners.size(), near.flow.size()) << preset;  // no corners of its own
      if (d.behaviour == Behaviour::kAvoid) turn = d.command.turn < 0 ? -1 : 1;
    }
    EXPECT_EQ(turn, -1) << preset << ": the rock is on the left, so the turn is to the right";
  }
}

// The first avoidance turn (+1 left, -1 right, 0 none) of the robust navigator with
// nav.avoid.exit_time_s = exit_s, fed `given` for 4 frames; each turn must be the exit trigger's,
// with the triggering cluster's exit time in the perception log.
int first_exit_turn(const GivenPerception& given, double exit_s) {
  NavParams p;
  EXPECT_TRUE(nav_preset("robust", p));
  p.perception = "oracle";
  p.avoid.exit_time_s = exit_s;
  EXPECT_GT(4.0, p.avoid.ttc_threshold_s) << "the rocks below are over the threshold";
  Navigator nav(p);
  const cv::Mat blank(280, 352, CV_8UC1, cv::Scalar(90));
  Frame f{blank, 0.0, cv::Vec3d(0, 0, 0), 0.0, 0.1};
  f.given = &given;
  for (int i = 0; i < 4; ++i) {
    f.t_s = i / 7.0;
    const Decision& d = nav.step(f);
    if (d.behaviour != Behaviour::kAvoid) continue;
    EXPECT_STREQ(d.reason, "cluster leaving the view sideways");
    const nlohmann::json log = perception_json(d);  // each cluster's exit time is logged
    bool logged = false;
    for (const auto& c : log["clusters"])
      logged = logged || (c["threat"] && c["exit_s"].is_number() && c["exit_s"] < exit_s);
    EXPECT_TRUE(logged) << log["clusters"].dump();
    return d.command.turn < 0 ? -1 : 1;
  }
  return 0;
}

// A rock near the right edge with a TTC over the threshold leaves the view before its TTC
// reaches it: with nav.avoid.exit_time_s it is avoided (to the left) while still in view.
TEST(Navigator, AnObstacleAboutToLeaveTheViewSidewaysIsAvoidedAboveTheThreshold) {
  // features in columns 300 and 320: the outer one leaves after 4 (1 - 144 / 175) = 0.71 s
  const GivenPerception rock = given_rock(4.0f, 300, 340);
  EXPECT_EQ(first_exit_turn(rock, 0.0), 0)
      << "without the exit trigger, a 4 s TTC is over the threshold";
  EXPECT_EQ(first_exit_turn(rock, 1.0), +1)
      << "the rock is on the right and leaving the view: turn left";
  // in the middle of the view (columns 160 and 180) the same TTC leaves it after 3.6 s or more
  EXPECT_EQ(first_exit_turn(given_rock(4.0f, 160, 200), 1.0), 0);
}

TEST(Navigator, TheOraclePerceptionWithoutGivenPerceptionIsAClearError) {
  NavParams p;
  p.perception = "oracle";
  Navigator nav(p);
  const cv::Mat blank(280, 352, CV_8UC1, cv::Scalar(90));
  EXPECT_THROW(nav.step({blank, 0.0, std::nullopt, std::nullopt, std::nullopt}),
               std::invalid_argument);
  p.perception = "psychic";
  EXPECT_THROW(Navigator{p}, std::invalid_argument);
}

TEST(Navigator, RejectsBadParametersByName) {
  NavParams p;
  p.lk.window_px = 12;
  EXPECT_THROW(Navigator{p}, std::invalid_argument);
  p = NavParams{};
  p.avoid.roi_top = 0.9;
  p.avoid.roi_bottom = 0.5;
  EXPECT_THROW(Navigator{p}, std::invalid_argument);
}

}  // namespace
}  // namespace roverloop::nav
