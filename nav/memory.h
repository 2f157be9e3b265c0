// A short memory of raised ground points (an extension of the paper, docs/navigator.md section 7).
//
// The camera sees the ground from about 0.4 m ahead of it and over a 50-degree field: a rock
// that passes under the view, or beside it, is out of the reactive behaviours' sight while it is
// still in the rover's way. The memory keeps the features that the ground model placed above the
// ground, as points on the ground plane of a dead-reckoned pose (odometry speed, heading sensor
// or gyro yaw), and forgets them after a time or a distance. It answers one question: does the
// rover's footprint, driven on under a given command for a short horizon, sweep over points that
// the camera no longer sees? Points still in view are left to the vision: a point in view that
// no cluster flags is not a threat.
#pragma once

#include <cstdint>
#include <vector>

#include "config/fields.h"
#include "nav/ground.h"

namespace roverloop::nav {

struct MemoryParams {
  bool enabled = false;          // the paper's navigator is purely reactive
  double keep_s = 8.0;           // a point is forgotten after this time
  double keep_range_m = 1.5;     // ... or when it lies this far from the turning centre
  double max_ahead_m = 1.0;      // only features nearer than this ahead of the camera are kept:
                                 // their places are the surest (a 1-frame TTC's error grows
                                 // with distance)
  double max_lateral_m = 0.8;    // ... and this close to the centre line
  double max_ttc_s = 5.0;        // ... of clusters whose TTC is under this: near threats, not
                                 // every raised feature
  double max_yaw_radps = 0.3;    // ... and only while the rover turns slower than this: in a
                                 // turn the flow is mostly the rotation's, and what remains
                                 // after de-rotation places features worst
  int capacity = 1024;           // points held at most (the oldest go first)
  double front_m = 0.20;         // the footprint: its front ahead of the turning centre,
  double rear_m = 0.20;          //   its rear behind it,
  double half_width_m = 0.19;    //   half its width (the rover's 0.165 m and a margin)
  double horizon_s = 1.5;        // the footprint is swept over this much time of the command
  double step_s = 0.1;           // ... in steps of this much
  double turn_rate_radps = 1.2;  // the rover's yaw rate at a turn command of 1 (tracks slip)
  int min_points = 3;            // points out of view in the sweep that block a command,
  int min_frames = 2;            //   seen on at least this many frames
  double view_margin_px = 4;     // a point projecting this close to the image edge is out of view
  double side_step_deg = 15;     // headings tried, in steps of this, for the way out of a block
  double side_max_deg = 90;      // ... up to this far from the heading
};

template <class V>
void visit_fields(MemoryParams& p, V& v) {
  v.field({"enabled", 0, 1, "", "remember raised points that left the view"}, p.enabled);
  v.field({"keep_s", 0, 600, "s", "time a point is remembered"}, p.keep_s);
  v.field({"keep_range_m", 0, 100, "m", "distance beyond which a point is forgotten"},
          p.keep_range_m);
  v.field({"max_ahead_m", 0, 100, "m", "features kept only nearer than this ahead"}, p.max_ahead_m);
  v.field({"max_lateral_m", 0, 100, "m", "features kept only this close to the centre line"},
          p.max_lateral_m);
  v.field({"max_ttc_s", 0, 1000, "s", "features kept only from clusters under this TTC"},
          p.max_ttc_s);
  v.field({"max_yaw_radps", 0, 100, "rad/s", "features kept only while turning slower than this"},
          p.max_yaw_radps);
  v.field({"capacity", 1, 100000, "", "points held at most"}, p.capacity);
  v.field({"front_m", 0, 10, "m", "footprint's front ahead of the turning centre"}, p.front_m);
  v.field({"rear_m", 0, 10, "m", "footprint's rear behind the turning centre"}, p.rear_m);
  v.field({"half_width_m", 0.01, 10, "m", "half the footprint's width"}, p.half_width_m);
  v.field({"horizon_s", 0, 60, "s", "time over which a command's footprint is swept"}, p.horizon_s);
  v.field({"step_s", 0.01, 10, "s", "step of the sweep"}, p.step_s);
  v.field({"turn_rate_radps", 0.01, 100, "rad/s", "yaw rate at turn command 1"}, p.turn_rate_radps);
  v.field({"min_points", 1, 10000, "", "remembered points that block a command"}, p.min_points);
  v.field({"min_frames", 1, 1000, "", "frames those points come from, at least"}, p.min_frames);
  v.field({"side_step_deg", 1, 180, "deg", "step of the headings tried for the way out"},
          p.side_step_deg);
  v.field({"side_max_deg", 1, 180, "deg", "farthest heading tried for the way out"},
          p.side_max_deg);
  v.field({"view_margin_px", 0, 1000, "px", "margin inside which a point is out of view"},
          p.view_margin_px);
}

// The rover's pose on the ground plane as the navigator reckons it: x, y (m) and yaw (rad,
// counter-clockwise from +x), the turning centre's.
struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

struct MemoryPoint {
  double x = 0, y = 0;  // on the ground plane of the reckoned pose, m
  float height_m = 0;   // above the ground, as placed
  int64_t frame = 0;    // the frame that placed it
  double t_s = 0;
};

// What a sweep found: the points out of view under the footprint, and on which side.
struct MemoryVerdict {
  bool blocked = false;
  int points = 0;
  int left = 0, right = 0;  // of those points, left and right of the rover's centre line now
};

class ObstacleMemory {
 public:
  // The parameters must pass config::check_ranges (the navigator checks all of its parameters).
  ObstacleMemory(const MemoryParams& p, const CameraParams& cam);

  // Forgets what is too old or too far from `pose`, then keeps the places of this frame's
  // obstacle features that lie within max_ahead_m and max_lateral_m of the camera.
  void update(const Pose2& pose, int64_t frame, double t_s, const std::vector<FeaturePlace>& place,
              const cv::Size& image);

  // Sweeps the footprint from `pose` under a command (forward speed m/s, turn in [-1, 1]) and
  // counts the remembered points out of the camera's view that it covers.
  MemoryVerdict sweep(const Pose2& pose, double forward_mps, double turn) const {
    return sweep(pose, pose, forward_mps, turn);
  }
  // The same from `start`, with what is in view judged from the camera of `now`.
  MemoryVerdict sweep(const Pose2& now, const Pose2& start, double forward_mps, double turn) const;

  // Which way to turn on the spot before driving straight on: the side (+1 left, -1 right) whose
  // nearest heading in steps of `step_rad` (up to `max_rad` away) gives a straight sweep that is
  // not blocked; on a tie, away from the side with more points; 0 when none within max_rad is.
  int clear_side(const Pose2& pose, double forward_mps, double step_rad, double max_rad) const;

  const std::vector<MemoryPoint>& points() const { return points_; }
  void clear() { points_.clear(); }

 private:
  bool in_view(const Pose2& pose, const MemoryPoint& m) const;

  MemoryParams p_;
  CameraParams cam_;
  cv::Size image_{0, 0};
  std::vector<MemoryPoint> points_;
  mutable std::vector<int64_t> frames_;  // scratch of sweep()
};

}  // namespace roverloop::nav
