#include "tools/map_view.h"

#include <opencv2/imgproc.hpp>

namespace roverloop {

cv::Scalar behaviour_colour(nav::Behaviour b) {
  switch (b) {
    case nav::Behaviour::kAvoid:
      return {0, 80, 255};
    case nav::Behaviour::kStop:
      return {0, 0, 255};
    case nav::Behaviour::kTrack:
      return {255, 255, 0};
    case nav::Behaviour::kHeading:
      return {255, 160, 60};
    case nav::Behaviour::kCruise:
      break;
  }
  return {80, 230, 80};
}

MapView::MapView(const sim::World& world, const sim::Scenario& s, int px)
    : half_(world.terrain().half_size()), scale_(px / (2 * half_)), rover_(s.rover) {
  const sim::Terrain& t = world.terrain();
  const double lo = t.min_height(), hi = t.max_height();
  // the relief, shaded at the centre of every kShadeStep x kShadeStep block and interpolated
  // between (the shading's normal spans 0.15 m, several pixels): a ninth of the terrain lookups
  constexpr int kShadeStep = 3;
  const int n = std::max(1, (px + kShadeStep - 1) / kShadeStep);
  const double block_m = static_cast<double>(px) / n / scale_;
  cv::Mat shaded(n, n, CV_8UC3);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double x = -half_ + (c + 0.5) * block_m, y = half_ - (r + 0.5) * block_m;
      const Eigen::Vector3d nrm = t.normal(x, y, 0.15);
      const double shade =
          std::clamp(0.55 + 0.45 * nrm.dot(Eigen::Vector3d(-0.5, 0.5, 0.7).normalized()), 0.0, 1.0);
      const double h = hi > lo ? (t.height(x, y) - lo) / (hi - lo) : 0.5;
      const double v = 255 * shade * (0.75 + 0.25 * h);
      shaded.at<cv::Vec3b>(r, c) =
          cv::Vec3b(cv::saturate_cast<uint8_t>(0.55 * v), cv::saturate_cast<uint8_t>(0.68 * v),
                    cv::saturate_cast<uint8_t>(0.95 * v));
    }
  cv::resize(shaded, background_, cv::Size(px, px), 0, 0, cv::INTER_LINEAR);
  const double hazard =
      s.limits.hazard_height_m > 0 ? s.limits.hazard_height_m : s.rover.clearance_m;
  for (const sim::Rock& k : world.rocks()) {
    const int rad = std::max(1, static_cast<int>(std::lround(0.5 * k.diameter_m * scale_)));
    const cv::Point c = to_px(k.base.x(), k.base.y());
    cv::circle(background_, c, rad, cv::Scalar(70, 62, 66), cv::FILLED, cv::LINE_AA);
    if (k.height_m > hazard)
      cv::circle(background_, c, rad, cv::Scalar(20, 20, 160), 1, cv::LINE_AA);
  }
  const sim::GoalParams& g = s.goal;
  const cv::Scalar goal(255, 255, 255);
  if (g.kind == "circle") {
    cv::circle(background_, to_px(g.x_m, g.y_m), static_cast<int>(g.radius_m * scale_), goal, 2,
               cv::LINE_AA);
  } else if (g.kind == "line") {
    const double a = g.heading_deg * M_PI / 180;
    const Eigen::Vector2d d(-std::sin(a), std::cos(a));
    const Eigen::Vector2d p(g.x_m, g.y_m);
    const Eigen::Vector2d p0 = p - 2 * half_ * d, p1 = p + 2 * half_ * d;
    cv::line(background_, to_px(p0.x(), p0.y()), to_px(p1.x(), p1.y()), goal, 2, cv::LINE_AA);
  } else if (g.kind == "target" && g.target_rock >= 1 &&
             g.target_rock <= static_cast<int>(world.rocks().size())) {
    const sim::Rock& k = world.rocks()[static_cast<size_t>(g.target_rock - 1)];
    cv::circle(background_, to_px(k.base.x(), k.base.y()),
               static_cast<int>((0.5 * k.diameter_m + g.stop_within_m) * scale_), goal, 1,
               cv::LINE_AA);
  }
}

cv::Point MapView::to_px(double x, double y) const {
  return {static_cast<int>(std::lround((x + half_) * scale_)),
          static_cast<int>(std::lround((half_ - y) * scale_))};
}

cv::Mat MapView::draw(const std::vector<sim::TrajectoryRow>& path,
                      const Eigen::Isometry3d& X_WB) const {
  cv::Mat m = background_.clone();
  for (size_t i = 1; i < path.size(); ++i)
    cv::line(m, to_px(path[i - 1].x_m, path[i - 1].y_m), to_px(path[i].x_m, path[i].y_m),
             behaviour_colour(path[i].behaviour), 2, cv::LINE_AA);
  std::vector<cv::Point> box;
  const double hl = 0.5 * rover_.length_m, hw = 0.5 * (rover_.gauge_m + rover_.track_width_m);
  for (const auto& [x, y] : {std::pair{hl, hw}, {hl, -hw}, {-hl, -hw}, {-hl, hw}}) {
    const Eigen::Vector3d p = X_WB * Eigen::Vector3d(x, y, 0);
    box.push_back(to_px(p.x(), p.y()));
  }
  cv::polylines(m, box, true, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  const Eigen::Vector3d nose = X_WB * Eigen::Vector3d(hl + 0.3, 0, 0);
  const Eigen::Vector3d c = X_WB.translation();
  cv::line(m, to_px(c.x(), c.y()), to_px(nose.x(), nose.y()), cv::Scalar(255, 255, 255), 1,
           cv::LINE_AA);
  int y = 16;
  for (nav::Behaviour b : {nav::Behaviour::kCruise, nav::Behaviour::kHeading,
                           nav::Behaviour::kAvoid, nav::Behaviour::kTrack, nav::Behaviour::kStop}) {
    cv::putText(m, nav::to_string(b), {6, y}, cv::FONT_HERSHEY_SIMPLEX, 0.4, behaviour_colour(b), 1,
                cv::LINE_AA);
    y += 14;
  }
  return m;
}

}  // namespace roverloop
