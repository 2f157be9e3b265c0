#include "nav/memory.h"

#include <algorithm>
#include <cmath>

namespace roverloop::nav {

ObstacleMemory::ObstacleMemory(const MemoryParams& p, const CameraParams& cam) : p_(p), cam_(cam) {
  points_.reserve(static_cast<size_t>(p_.capacity));
  frames_.reserve(static_cast<size_t>(p_.capacity));
}

void ObstacleMemory::update(const Pose2& pose, int64_t frame, double t_s,
                            const std::vector<FeaturePlace>& place, const cv::Size& image) {
  image_ = image;
  const double range2 = p_.keep_range_m * p_.keep_range_m;
  std::erase_if(points_, [&](const MemoryPoint& m) {
    const double dx = m.x - pose.x, dy = m.y - pose.y;
    return t_s - m.t_s > p_.keep_s || dx * dx + dy * dy > range2;
  });
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  for (const FeaturePlace& f : place) {
    if (!(f.ahead_m > 0 && f.ahead_m < p_.max_ahead_m) || std::abs(f.lateral_m) > p_.max_lateral_m)
      continue;
    if (static_cast<int>(points_.size()) >= p_.capacity) points_.erase(points_.begin());
    // ahead of the camera along the heading, lateral to its right
    const double along = cam_.lever_m + f.ahead_m;
    points_.push_back({pose.x + along * c + f.lateral_m * s, pose.y + along * s - f.lateral_m * c,
                       f.height_m, frame, t_s});
  }
}

// The point's place in the camera of `pose` (the nominal tilt and height), projected: out of view
// when behind the camera or outside the image less the margin.
bool ObstacleMemory::in_view(const Pose2& pose, const MemoryPoint& m) const {
  if (image_.width <= 0) return false;
  const double dx = m.x - pose.x, dy = m.y - pose.y;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double ahead = dx * c + dy * s - cam_.lever_m;
  const double right = dx * s - dy * c;
  const double tilt = cam_.tilt_deg * M_PI / 180.0;
  const double drop = cam_.height_m - m.height_m;  // below the camera
  const double y = -ahead * std::sin(tilt) + drop * std::cos(tilt);
  const double z = ahead * std::cos(tilt) + drop * std::sin(tilt);
  if (z <= 1e-3) return false;
  const double u = cam_.fx_px * right / z + cam_.cx_px;
  const double v = cam_.fy_px * y / z + cam_.cy_px;
  const double mg = p_.view_margin_px;
  return u >= mg && u <= image_.width - 1 - mg && v >= mg && v <= image_.height - 1 - mg;
}

int ObstacleMemory::clear_side(const Pose2& pose, double forward_mps, double step_rad,
                               double max_rad) const {
  const MemoryVerdict here = sweep(pose, forward_mps, 0.0);
  const int away = here.left >= here.right ? -1 : +1;
  for (double a = step_rad; a <= max_rad + 1e-9; a += step_rad) {
    const bool first = !sweep(pose, {pose.x, pose.y, pose.yaw + away * a}, forward_mps, 0).blocked;
    if (first) return away;
    if (!sweep(pose, {pose.x, pose.y, pose.yaw - away * a}, forward_mps, 0).blocked) return -away;
  }
  return 0;
}

MemoryVerdict ObstacleMemory::sweep(const Pose2& now, const Pose2& pose, double forward_mps,
                                    double turn) const {
  MemoryVerdict out;
  frames_.clear();
  const double c0 = std::cos(pose.yaw), s0 = std::sin(pose.yaw);
  const int steps = static_cast<int>(std::ceil(p_.horizon_s / p_.step_s));
  const double w = turn * p_.turn_rate_radps;
  auto covers = [&](const Pose2& q, const MemoryPoint& m) {
    const double dx = m.x - q.x, dy = m.y - q.y;
    const double c = std::cos(q.yaw), s = std::sin(q.yaw);
    const double u = dx * c + dy * s, v = -dx * s + dy * c;
    return u < p_.front_m && u > -p_.rear_m && std::abs(v) < p_.half_width_m;
  };
  for (const MemoryPoint& m : points_) {
    // a point already under the footprint is behind the choice of a command (the rover is over
    // it, or it was placed wrong); one the camera still sees is the vision's to judge
    if (covers(now, m) || in_view(now, m)) continue;
    Pose2 q = pose;
    bool hit = covers(q, m);  // from another start than now, the start itself counts
    for (int k = 1; k <= steps && !hit; ++k) {
      const double mid = q.yaw + 0.5 * w * p_.step_s;
      q.x += forward_mps * p_.step_s * std::cos(mid);
      q.y += forward_mps * p_.step_s * std::sin(mid);
      q.yaw += w * p_.step_s;
      hit = covers(q, m);
    }
    if (!hit) continue;
    ++out.points;
    const double v = -(m.x - pose.x) * s0 + (m.y - pose.y) * c0;
    (v > 0 ? out.left : out.right)++;
    frames_.push_back(m.frame);
  }
  std::sort(frames_.begin(), frames_.end());
  const auto distinct = std::unique(frames_.begin(), frames_.end()) - frames_.begin();
  out.blocked = out.points >= p_.min_points && distinct >= p_.min_frames;
  return out;
}

}  // namespace roverloop::nav
