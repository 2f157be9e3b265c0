#include "nav/overlay.h"

#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace roverloop::nav {

cv::Scalar cluster_colour(int i) {
  static const cv::Scalar kColours[] = {
      {255, 80, 80},  {80, 255, 80},  {80, 80, 255},  {255, 255, 60}, {255, 60, 255},
      {60, 255, 255}, {255, 160, 40}, {160, 40, 255}, {40, 255, 160}, {200, 200, 200}};
  return kColours[i % (sizeof(kColours) / sizeof(kColours[0]))];
}

void draw_overlay(const cv::Mat& image, const Decision& d, cv::Mat& out, const OverlayStyle& st) {
  cv::Mat bgr;
  if (image.channels() == 1)
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  else
    bgr = image;
  const double s = st.scale;
  cv::resize(bgr, out, cv::Size(), s, s, cv::INTER_NEAREST);
  auto P = [s](cv::Point2f p) { return cv::Point(cvRound(p.x * s), cvRound(p.y * s)); };
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  char buf[96];

  for (const cv::Point2f& c : d.corners) cv::circle(out, P(c), 2, {0, 200, 255}, 1, cv::LINE_AA);
  for (size_t i = 0; i < d.flow.size(); ++i) {
    const FlowVector& f = d.flow[i];
    const cv::Point2f tip = f.from + (f.to - f.from) * static_cast<float>(st.flow_gain);
    const int c = i < d.flow_cluster.size() ? d.flow_cluster[i] : 0;
    cv::arrowedLine(out, P(f.from), P(tip), cluster_colour(c), 1, cv::LINE_AA, 0, 0.25);
  }
  for (size_t c = 0; c < d.clusters.size(); ++c) {
    const ClusterInfo& k = d.clusters[c];
    const cv::Scalar col = cluster_colour(static_cast<int>(c));
    cv::circle(out, P(k.centroid), k.threat ? 9 : 6, col, k.threat ? 3 : 2, cv::LINE_AA);
    if (k.ttc.ok)
      std::snprintf(buf, sizeof buf, "%.1fs", k.ttc.value_s);
    else
      std::snprintf(buf, sizeof buf, "n=%d", k.members);
    cv::putText(out, buf, P(k.centroid) + cv::Point(8, -6), font, 0.4, {0, 0, 0}, 3, cv::LINE_AA);
    cv::putText(out, buf, P(k.centroid) + cv::Point(8, -6), font, 0.4, col, 1, cv::LINE_AA);
  }
  if (d.foe.ok) {
    const cv::Point f = P(d.foe.foe);
    cv::drawMarker(out, f, {0, 0, 255}, cv::MARKER_CROSS, 24, 2, cv::LINE_AA);
    cv::circle(out, f, 12, {0, 0, 255}, 1, cv::LINE_AA);
  }
  if (d.target.designated) {
    const cv::Scalar col = d.target.lost ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 255, 255);
    const cv::Point t = P(d.target.position);
    cv::rectangle(out, t - cv::Point(10, 10), t + cv::Point(10, 10), col, 2);
    if (d.target.ttc_ok) {
      std::snprintf(buf, sizeof buf, "target %.1fs", d.target.ttc_s);
      cv::putText(out, buf, t + cv::Point(12, 14), font, 0.45, col, 1, cv::LINE_AA);
    }
  }
  // banner: frame, behaviour, command, FOE state
  cv::rectangle(out, {0, 0}, {out.cols, 22}, {0, 0, 0}, cv::FILLED);
  std::snprintf(buf, sizeof buf, "#%lld %s  fwd %.2f turn %+.2f  FOE %s  n=%zu",
                static_cast<long long>(d.frame), to_string(d.behaviour), d.command.forward,
                d.command.turn, to_string(d.foe.status), d.flow.size());
  const cv::Scalar bcol = d.behaviour == Behaviour::kAvoid   ? cv::Scalar(0, 80, 255)
                          : d.behaviour == Behaviour::kStop  ? cv::Scalar(0, 0, 255)
                          : d.behaviour == Behaviour::kTrack ? cv::Scalar(255, 255, 0)
                                                             : cv::Scalar(0, 255, 0);
  cv::putText(out, buf, {4, 16}, font, 0.45, bcol, 1, cv::LINE_AA);
  // turn arrow at the bottom centre
  const cv::Point base(out.cols / 2, out.rows - 12);
  const cv::Point tip =
      base + cv::Point(cvRound(-d.command.turn * 60), -cvRound(d.command.forward * 40));
  cv::arrowedLine(out, base, tip, bcol, 3, cv::LINE_AA, 0, 0.3);
}

}  // namespace roverloop::nav
