#include "nav/memory.h"

#include <gtest/gtest.h>

namespace roverloop::nav {
namespace {

const cv::Size kImage{352, 280};

// One raised feature at a place relative to the camera of the pose it was seen from.
FeaturePlace raised(double ahead_m, double lateral_m, double height_m = 0.10) {
  FeaturePlace f;
  f.ahead_m = static_cast<float>(ahead_m);
  f.lateral_m = static_cast<float>(lateral_m);
  f.height_m = static_cast<float>(height_m);
  return f;
}

struct Memory {
  MemoryParams p;
  CameraParams cam;  // 0.27 m up, 12 degrees down, 0.13 m ahead of the turning centre
  Memory() { p.enabled = true; }
  // the same places seen on `frames` frames from `pose`
  ObstacleMemory seen(const Pose2& pose, const std::vector<FeaturePlace>& place, int frames) {
    ObstacleMemory m(p, cam);
    for (int k = 0; k < frames; ++k) m.update(pose, k, 0.1 * k, place, kImage);
    return m;
  }
};

TEST(ObstacleMemory, ARockThatPassedUnderTheViewBlocksTheWayAhead) {
  Memory t;
  t.p.horizon_s = 5.0;  // the sweep reaches 1 m at 0.2 m/s
  // three points of a rock 0.9 m ahead of the camera, seen on 3 frames from the origin
  ObstacleMemory m = t.seen({}, {raised(0.9, 0.0), raised(0.92, 0.05), raised(0.9, -0.05)}, 3);
  EXPECT_EQ(m.points().size(), 9u);
  // still in view 0.2 m on: the vision's to judge, however far the sweep reaches
  EXPECT_FALSE(m.sweep({0.2, 0, 0}, 0.2, 0.0).blocked);
  // 0.7 m on it lies 0.2 m ahead of the camera, under the lowest row
  const MemoryVerdict v = m.sweep({0.7, 0, 0}, 0.2, 0.0);
  EXPECT_TRUE(v.blocked);
  EXPECT_EQ(v.points, 9);
  // the rover reversing or standing still sweeps nothing of it
  EXPECT_FALSE(m.sweep({0.7, 0, 0}, 0.0, 0.0).blocked);
  // a short horizon does not reach it from further back: 0.1 m on, 1.5 s at 0.2 m/s
  t.p.horizon_s = 1.5;
  ObstacleMemory near = t.seen({}, {raised(0.9, 0.0), raised(0.92, 0.05), raised(0.9, -0.05)}, 3);
  EXPECT_FALSE(near.sweep({0.45, 0, 0}, 0.2, 0.0).blocked);
  EXPECT_TRUE(near.sweep({0.7, 0, 0}, 0.2, 0.0).blocked);
}

TEST(ObstacleMemory, KeepsOnlyNearFeaturesAndNeedsEvidenceFromSeveralFrames) {
  Memory t;
  const Pose2 under{0.7, 0, 0};  // from where the points below lie under the view
  // features too far ahead or aside, or behind the camera
  ObstacleMemory none = t.seen({}, {raised(1.2, 0), raised(0.9, 0.9), raised(-0.1, 0)}, 3);
  EXPECT_TRUE(none.points().empty());
  // enough points, but from one frame only
  ObstacleMemory one = t.seen({}, {raised(0.9, 0.0), raised(0.92, 0.05), raised(0.9, -0.05)}, 1);
  EXPECT_FALSE(one.sweep(under, 0.2, 0.0).blocked);
  // several frames, too few points
  ObstacleMemory few = t.seen({}, {raised(0.9, 0.0)}, 2);
  EXPECT_FALSE(few.sweep(under, 0.2, 0.0).blocked);
  EXPECT_EQ(few.sweep(under, 0.2, 0.0).points, 2);
}

TEST(ObstacleMemory, ForgetsOldAndDistantPoints) {
  Memory t;
  t.p.keep_s = 1.0;
  ObstacleMemory m = t.seen({}, {raised(0.9, 0.0)}, 2);
  ASSERT_EQ(m.points().size(), 2u);
  m.update({0.1, 0, 0}, 20, 1.05, {}, kImage);  // the first, seen at t = 0, is older
  EXPECT_EQ(m.points().size(), 1u);
  m.update({2.6, 0, 0}, 21, 1.06, {}, kImage);  // 1.6 m behind: beyond keep_range_m
  EXPECT_TRUE(m.points().empty());
}

TEST(ObstacleMemory, AnArcSweepsWhatTheStraightLegPasses) {
  Memory t;
  // a rock ahead and left of the rover, beside the view: 0.3 m ahead of the turning centre,
  // 0.25 m left (outside the footprint's 0.19 m half width), put there from the pose it was seen
  // from 0.5 m further back
  ObstacleMemory m =
      t.seen({-0.5, 0, 0}, {raised(0.67, -0.25), raised(0.69, -0.25), raised(0.67, -0.27)}, 3);
  const Pose2 now{0, 0, 0};
  EXPECT_FALSE(m.sweep(now, 0.2, 0.0).blocked) << "straight on passes it";
  const MemoryVerdict left = m.sweep(now, 0.2, 0.5);
  EXPECT_TRUE(left.blocked) << "an arc to the left runs over it";
  EXPECT_EQ(left.left, 9);  // 3 points on 3 frames
  EXPECT_EQ(left.right, 0);
  EXPECT_FALSE(m.sweep(now, 0.2, -0.5).blocked) << "an arc to the right leaves it";
  // the same seen from a rover facing +y: the memory is on the ground, not in the rover's frame
  ObstacleMemory turned = t.seen(
      {0, -0.5, M_PI / 2}, {raised(0.67, -0.25), raised(0.69, -0.25), raised(0.67, -0.27)}, 3);
  EXPECT_TRUE(turned.sweep({0, 0, M_PI / 2}, 0.2, 0.5).blocked);
  EXPECT_FALSE(turned.sweep({0, 0, M_PI / 2}, 0.2, -0.5).blocked);
}

TEST(ObstacleMemory, TheWayOutIsTheNearestClearHeading) {
  Memory t;
  // under the view ahead: a tight group of points 0.10-0.15 m left of the centre line, and a
  // sparser wall from the centre line to 0.6 m right. More of the points in the way lie left, so
  // the tie rule alone would turn right, along the wall; the nearest clear heading is to the left
  std::vector<FeaturePlace> points;
  for (double lat = -0.15; lat <= -0.099; lat += 0.01) points.push_back(raised(0.9, lat));
  for (double lat = 0.0; lat <= 0.6; lat += 0.05) points.push_back(raised(0.9, lat));
  ObstacleMemory m = t.seen({}, points, 3);
  const Pose2 now{0.7, 0, 0};
  const double step = 15 * M_PI / 180, most = 90 * M_PI / 180;
  const MemoryVerdict ahead = m.sweep(now, 0.2, 0.0);
  ASSERT_TRUE(ahead.blocked);
  EXPECT_GT(ahead.left, ahead.right);
  EXPECT_EQ(m.clear_side(now, 0.2, step, most), +1);
  // mirrored: to the right
  std::vector<FeaturePlace> mirrored;
  for (const FeaturePlace& f : points) mirrored.push_back(raised(f.ahead_m, -f.lateral_m));
  EXPECT_EQ(t.seen({}, mirrored, 3).clear_side(now, 0.2, step, most), -1);
  // nothing clear within 30 degrees either way
  EXPECT_EQ(m.clear_side(now, 0.2, step, 30 * M_PI / 180), 0);
}

}  // namespace
}  // namespace roverloop::nav
