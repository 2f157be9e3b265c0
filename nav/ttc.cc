#include "nav/ttc.h"

#include <algorithm>
#include <cmath>

namespace roverloop::nav {

void feature_ttc(const std::vector<FlowVector>& flow, const FoeResult& foe, double dt_s,
                 const TtcParams& p, std::vector<FeatureTtc>& out) {
  out.assign(flow.size(), FeatureTtc{});
  if (!foe.ok || !foe.expanding || !(dt_s > 0.0)) return;
  for (size_t i = 0; i < flow.size(); ++i) {
    const cv::Point2f radial = flow[i].from - foe.foe;  // eq. 6: from the start of the vector
    const cv::Point2f v = flow[i].to - flow[i].from;    // eq. 7
    const double d = std::hypot(radial.x, radial.y);
    const double n = std::hypot(v.x, v.y);
    // the feature must move away from the FOE; one moving towards it is an outlier
    if (d < p.min_foe_distance_px || n <= 0.0 || radial.dot(v) <= 0.f) continue;
    const double frames = std::min(d / n, p.max_ttc_s / dt_s);
    out[i].frames = static_cast<float>(frames);
    out[i].seconds = static_cast<float>(frames * dt_s);
    out[i].ok = true;
  }
}

void feature_ttc(const std::vector<FlowVector>& flow, const std::vector<cv::Point2f>& anchors,
                 const std::vector<double>& spans_s, const FoeResult& foe, double dt_s,
                 const TtcParams& p, std::vector<FeatureTtc>& out) {
  out.assign(flow.size(), FeatureTtc{});
  if (!foe.ok || !foe.expanding || !(dt_s > 0.0)) return;
  for (size_t i = 0; i < flow.size() && i < anchors.size() && i < spans_s.size(); ++i) {
    const cv::Point2f radial = anchors[i] - foe.foe;
    const cv::Point2f v = flow[i].to - anchors[i];
    const double d = std::hypot(radial.x, radial.y);
    const double n = std::hypot(v.x, v.y);
    if (d < p.min_foe_distance_px || n <= 0.0 || radial.dot(v) <= 0.f || !(spans_s[i] > 0.0))
      continue;
    const double seconds = std::min(spans_s[i] * d / n, p.max_ttc_s);
    out[i].frames = static_cast<float>(seconds / dt_s);
    out[i].seconds = static_cast<float>(seconds);
    out[i].ok = true;
  }
}

void cluster_ttc(const std::vector<FeatureTtc>& ttc, const std::vector<int>& labels, int clusters,
                 const TtcParams& p, std::vector<ClusterTtc>& out, std::vector<float>& scratch) {
  out.assign(clusters, ClusterTtc{});
  const size_t n = std::min(ttc.size(), labels.size());
  for (int k = 0; k < clusters; ++k) {
    ClusterTtc& c = out[k];
    scratch.clear();
    double sum = 0.0;
    for (size_t i = 0; i < n; ++i) {
      if (labels[i] != k || !ttc[i].ok) continue;
      scratch.push_back(ttc[i].seconds);
      sum += ttc[i].seconds;
    }
    c.count = static_cast<int>(scratch.size());
    if (c.count == 0) continue;
    c.mean_s = static_cast<float>(sum / c.count);
    std::nth_element(scratch.begin(), scratch.begin() + c.count / 2, scratch.end());
    c.median_s = scratch[c.count / 2];
    c.value_s = p.cluster_median ? c.median_s : c.mean_s;
    c.ok = c.count >= p.min_cluster_features;
  }
}

}  // namespace roverloop::nav
