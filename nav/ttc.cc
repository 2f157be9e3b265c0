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

void cluster_ttc(const std::vector<FeatureTtc>& ttc, const std::vector<int>& labels, int clusters,
                 const TtcParams& p, std::vector<ClusterTtc>& out) {
  out.assign(clusters, ClusterTtc{});
  for (size_t i = 0; i < ttc.size() && i < labels.size(); ++i) {
    if (!ttc[i].ok) continue;
    ClusterTtc& c = out[labels[i]];
    c.mean_s += ttc[i].seconds;
    c.mean_frames += ttc[i].frames;
    ++c.count;
  }
  for (ClusterTtc& c : out) {
    if (c.count == 0) continue;
    c.mean_s /= static_cast<float>(c.count);
    c.mean_frames /= static_cast<float>(c.count);
    c.ok = c.count >= p.min_cluster_features;
  }
}

}  // namespace roverloop::nav
