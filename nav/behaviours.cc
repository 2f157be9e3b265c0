#include "nav/behaviours.h"

#include <algorithm>
#include <cmath>

namespace roverloop::nav {

const char* to_string(Behaviour b) {
  switch (b) {
    case Behaviour::kCruise:
      return "cruise";
    case Behaviour::kAvoid:
      return "avoid";
    case Behaviour::kTrack:
      return "track";
    case Behaviour::kStop:
      return "stop";
    case Behaviour::kHeading:
      return "heading";
  }
  return "?";
}

Command heading_command(const HeadingParams& p, double heading_rad, double forward) {
  const double err = std::remainder(p.goal_deg * M_PI / 180.0 - heading_rad, 2 * M_PI);
  if (std::abs(err) < p.deadband_deg * M_PI / 180.0) return {forward, 0.0};
  return {forward, std::clamp(p.gain_per_rad * err, -p.max_turn, p.max_turn)};
}

void check(const AvoidParams& p, const std::string& prefix) {
  config::check_ranges(p, prefix);
  check_rules(p, prefix);
}

void check_rules(const AvoidParams& p, const std::string& prefix) {
  if (p.roi_top >= p.roi_bottom)
    throw std::invalid_argument(prefix + ".roi_top must be smaller than " + prefix + ".roi_bottom");
}

ObstacleAvoidance::ObstacleAvoidance(const AvoidParams& p) : p_(p) {}

void ObstacleAvoidance::update(const std::vector<ClusterView>& clusters, int height,
                               AvoidState& s) const {
  // the most urgent cluster under the threshold (or about to leave the view), inside the rows of
  // interest
  s.trigger = -1;
  s.leaving = false;
  const float threshold = static_cast<float>(p_.ttc_threshold_s);
  const float exit = static_cast<float>(p_.exit_time_s);
  float best = std::numeric_limits<float>::infinity();
  for (size_t i = 0; i < clusters.size(); ++i) {
    const ClusterView& c = clusters[i];
    const double row = c.centroid.y / std::max(height, 1);
    if (!c.ttc.ok || row < p_.roi_top || row > p_.roi_bottom) continue;
    const bool under = c.ttc.value_s < threshold || (exit > 0 && c.exit_s < exit);
    if (under && c.ttc.value_s < best) {
      best = c.ttc.value_s;
      s.trigger = static_cast<int>(i);
    }
  }
  s.streak = s.trigger >= 0 ? s.streak + 1 : 0;
  // a manoeuvre under way goes on with every trigger; a new one waits for confirm_frames
  if (s.trigger >= 0 && !s.active && s.streak < p_.confirm_frames) s.trigger = -1;
  if (s.trigger >= 0 && best < p_.stop_ttc_s) s.stopped = true;
  if (s.trigger >= 0) {
    const ClusterView& c = clusters[s.trigger];
    // most features on the left: turn right (and vice versa); a turn under way keeps its side
    const int dir = c.left >= c.right ? -1 : +1;
    if (!s.active) s.direction = dir;
    s.active = true;
    s.hold_left = p_.hold_frames;
    s.trigger_ttc_s = c.ttc.value_s;
    s.leaving = !(c.ttc.value_s < threshold);
  } else if (s.active) {
    if (s.hold_left > 0) {
      --s.hold_left;
    } else {
      s.active = false;
      s.direction = 0;
    }
  }
}

Command ObstacleAvoidance::command(const AvoidState& s) const {
  if (s.stopped) return {};
  return {p_.forward, p_.turn * s.direction};
}

TargetTracking::TargetTracking(const TargetParams& p) : p_(p) {}

void TargetTracking::update(const std::vector<FlowVector>& flow, const FoeResult& foe, double ref_x,
                            double dt_s, const cv::Size& image, TargetState& s) const {
  if (!s.designated || s.reached) return;
  const float m = static_cast<float>(p_.edge_margin_px);
  if (s.tracked && (s.position.x < m || s.position.y < m ||
                    s.position.x > static_cast<float>(image.width) - 1 - m ||
                    s.position.y > static_cast<float>(image.height) - 1 - m))
    s.tracked = false;
  if (!s.tracked) {
    s.lost = true;
    s.ttc_ok = false;
    return;
  }
  s.offset_px = s.position.x - ref_x;

  // expansion of the support features around the target: s_t / s_{t-1} = Z_{t-1} / Z_t, so
  // TTC_t = s_{t-1} / (s_t - s_{t-1}) frames (the FOE-free form of eq. 5)
  const double r2 = p_.support_radius_px * p_.support_radius_px;
  double spread_prev = 0, spread_cur = 0;
  int support = 0;
  for (const FlowVector& f : flow) {
    const cv::Point2f dp = f.from - s.previous;
    if (dp.dot(dp) > r2) continue;
    const cv::Point2f dc = f.to - s.position;
    spread_prev += std::hypot(dp.x, dp.y);
    spread_cur += std::hypot(dc.x, dc.y);
    ++support;
  }
  s.support = support;
  double rate = 0;
  bool have_rate = false;
  if (support >= p_.min_support && spread_prev > 0) {
    rate = (spread_cur - spread_prev) / spread_prev;
    have_rate = true;
  } else if (foe.ok && foe.expanding) {  // eq. 5–7 on the target point itself
    const cv::Point2f radial = s.previous - foe.foe;
    const cv::Point2f v = s.position - s.previous;
    const double d = std::hypot(radial.x, radial.y);
    if (d > 1.0) {
      rate = radial.dot(v) / (d * d);
      have_rate = true;
    }
  }
  if (have_rate) {
    s.rate_per_frame =
        s.rate_init ? p_.ttc_smoothing * rate + (1 - p_.ttc_smoothing) * s.rate_per_frame : rate;
    s.rate_init = true;
  }
  s.ttc_ok = s.rate_init && s.rate_per_frame > 0 && dt_s > 0;
  s.ttc_s = s.ttc_ok ? static_cast<float>(dt_s / s.rate_per_frame) : 0.f;
  s.under_frames = s.ttc_ok && s.ttc_s < p_.stop_ttc_s ? s.under_frames + 1 : 0;
  if (s.under_frames >= p_.confirm_frames) s.reached = true;
}

Command TargetTracking::command(const TargetState& s) const {
  if (s.reached) return {0.0, 0.0};
  // keep the target inside a window around the FOE: steer only when it leaves the window
  double turn = 0.0;
  if (std::fabs(s.offset_px) > p_.window_px) turn = -p_.turn_gain_per_px * s.offset_px;
  return {p_.forward, std::clamp(turn, -1.0, 1.0)};
}

}  // namespace roverloop::nav
