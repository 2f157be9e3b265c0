#include "sim/oracle.h"

#include <algorithm>
#include <cmath>

#include "sim/ground_truth.h"

namespace roverloop::sim {

Oracle::Oracle(const Scenario& s, const Intrinsics& K, const World& world)
    : K_(K),
      rays_(K.rays()),
      stride_(std::max(1, static_cast<int>(std::lround(s.nav.corners.min_distance_px)))),
      border_(std::max(0, s.nav.corners.border_px)),
      max_ttc_s_(s.nav.ttc.max_ttc_s),
      corridor_m_(s.nav.ground.enabled ? s.nav.ground.corridor_half_width_m : 0.0) {
  const double hazard = hazard_height_m(s);
  hazard_.assign(kRoverId, 0);
  for (const Rock& r : world.rocks())
    if (r.id > 0 && r.id < kRoverId && r.height_m > hazard) hazard_[r.id] = 1;
}

void Oracle::perceive(const CameraImage& now, const Eigen::Isometry3d& X_WC_prev,
                      const Eigen::Isometry3d& X_WC_now, double dt_s,
                      nav::GivenPerception& out) const {
  out.flow.clear();
  out.ttc.clear();
  out.obstacle.clear();
  out.foe = nav::FoeResult{};
  if (!(dt_s > 0) || now.depth_m.empty()) return;
  const Eigen::Isometry3d X_12 = X_WC_prev.inverse() * X_WC_now;  // frame t -> frame t-1
  const int w = now.depth_m.cols, h = now.depth_m.rows;
  for (int v = border_; v < h - border_; v += stride_) {
    const cv::Vec2f* ray = rays_.ptr<cv::Vec2f>(v);
    const float* depth = now.depth_m.ptr<float>(v);
    const uint16_t* id = now.instances.ptr<uint16_t>(v);
    for (int u = border_; u < w - border_; u += stride_) {
      const double z = depth[u];
      if (z <= 0 || id[u] == kRoverId || id[u] == kSkyId) continue;
      const Eigen::Vector3d p2(ray[u][0] * z, ray[u][1] * z, z);
      const Eigen::Vector3d p1 = X_12 * p2;  // the same point in the previous camera
      if (p1.z() <= 0) continue;
      const Eigen::Vector2d from = K_.project(p1);
      if (from.x() < 0 || from.y() < 0 || from.x() > w - 1 || from.y() > h - 1) continue;
      out.flow.push_back({cv::Point2f(static_cast<float>(from.x()), static_cast<float>(from.y())),
                          cv::Point2f(static_cast<float>(u), static_cast<float>(v))});
      // the true TTC, clamped as the navigator clamps its own (a point that does not approach
      // is at the clamp)
      const double rate = (p1.z() - z) / dt_s;
      const double seconds = rate > 0 ? std::min(z / rate, max_ttc_s_) : max_ttc_s_;
      nav::FeatureTtc t;
      t.seconds = static_cast<float>(seconds);
      t.frames = static_cast<float>(seconds / dt_s);
      t.ok = true;
      out.ttc.push_back(t);
      const bool in_corridor = corridor_m_ <= 0 || std::abs(p2.x()) < corridor_m_;
      out.obstacle.push_back(in_corridor && id[u] < hazard_.size() ? hazard_[id[u]] : 0);
    }
  }
  nav::FoeResult& foe = out.foe;
  foe.vectors_in = static_cast<int>(out.flow.size());
  if (const auto e = foe_truth(K_, X_WC_prev, X_WC_now)) {
    foe.foe = cv::Point2f(static_cast<float>(e->x()), static_cast<float>(e->y()));
    foe.ok = true;
    foe.status = nav::FoeStatus::kOk;
    foe.vectors_used = foe.vectors_in;
    foe.conditioning = 1.0;
  } else {
    foe.status = nav::FoeStatus::kNoMotion;  // the camera does not move forward
  }
}

}  // namespace roverloop::sim
