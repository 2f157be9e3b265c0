// Time-to-contact (the paper's eq. 5–7): a feature's distance from the FOE over the length of
// its flow vector, in frames; times the frame interval, in seconds. With the start point of the
// vector (eq. 6) this is the TTC at the current frame, Z_t / T_z for a static point.
// Unreliable near the FOE, where both terms go to zero, so such features get none.
//
// Over a longer baseline (an extension of the paper): with the feature's position a frames
// before, its distance from the FOE then, d_a = f X / Z_a, over its displacement since,
// f X (1/Z - 1/Z_a), is Z / (Z_a - Z): the TTC now in units of the baseline's duration. The
// displacement grows with the baseline while the tracking error does not, which helps far
// features whose frame-to-frame flow is a fraction of a pixel, as long as the direction of travel
// holds over the baseline (on the tracked rover it does not: docs/navigator.md, section 5). One
// frame back it is the paper's formula exactly.
#pragma once

#include <vector>

#include "config/fields.h"
#include "nav/foe.h"

namespace roverloop::nav {

inline constexpr int kMaxTtcBaseline = 8;  // the longest TTC baseline the navigator keeps, frames

struct TtcParams {
  // features nearer the FOE get no TTC (docs/domain.md section 6: unreliable there)
  double min_foe_distance_px = 8.0;
  int min_cluster_features = 3;  // a cluster's TTC needs this many features with a TTC
  double max_ttc_s = 1000.0;     // larger values are clamped (a feature at infinity)
  bool cluster_median = true;    // a cluster's TTC is the median of its features (robust
                                 // near the FOE, docs/domain.md section 6); false: the paper's mean
  int baseline_frames = 1;       // a feature's TTC from its position this many frames back (or
                                 // as far back as it is tracked); 1: the paper's, frame to frame
  double baseline_max_yaw_radps = 0.05;  // a baseline reaches back no further than the last
                                         // frame the gyro turned faster than this (a curved path
                                         // has no one direction of travel)
};

template <class V>
void visit_fields(TtcParams& p, V& v) {
  v.field({"min_foe_distance_px", 0, 1000, "px", "no TTC for features nearer the FOE"},
          p.min_foe_distance_px);
  v.field({"min_cluster_features", 1, 1000, "", "features with a TTC a cluster needs"},
          p.min_cluster_features);
  v.field({"max_ttc_s", 1, 1e9, "s", "clamp for large TTCs"}, p.max_ttc_s);
  v.field({"cluster_median", 0, 1, "", "cluster TTC is the median (true) or the mean (false)"},
          p.cluster_median);
  v.field({"baseline_frames", 1, kMaxTtcBaseline, "frames",
           "a feature's TTC over its track this many frames back (1: frame to frame)"},
          p.baseline_frames);
  v.field({"baseline_max_yaw_radps", 0, 100, "rad/s",
           "a TTC baseline starts after the last frame that turned faster"},
          p.baseline_max_yaw_radps);
}

struct FeatureTtc {
  float frames = 0.f;
  float seconds = 0.f;
  bool ok = false;
};

struct ClusterTtc {
  float value_s = 0.f;   // the cluster's TTC: median_s or mean_s (TtcParams::cluster_median)
  float mean_s = 0.f;    // mean TTC of the features with one, seconds (the paper's average)
  float median_s = 0.f;  // their median
  int count = 0;         // features with a TTC
  bool ok = false;       // count >= min_cluster_features
};

// TTC of every flow vector. dt_s <= 0 (no frame interval) or a failed FOE give none.
void feature_ttc(const std::vector<FlowVector>& flow, const FoeResult& foe, double dt_s,
                 const TtcParams& p, std::vector<FeatureTtc>& out);

// The same over longer baselines: flow vector i's start is replaced by `anchors[i]`, where the
// feature was `spans_s[i]` seconds before (rotation removed). `dt_s` converts to frames.
void feature_ttc(const std::vector<FlowVector>& flow, const std::vector<cv::Point2f>& anchors,
                 const std::vector<double>& spans_s, const FoeResult& foe, double dt_s,
                 const TtcParams& p, std::vector<FeatureTtc>& out);

// TTC per cluster; `labels` gives each flow vector's cluster in [0, clusters). `scratch` is
// working memory (reused, so that a warm call allocates nothing).
void cluster_ttc(const std::vector<FeatureTtc>& ttc, const std::vector<int>& labels, int clusters,
                 const TtcParams& p, std::vector<ClusterTtc>& out, std::vector<float>& scratch);

}  // namespace roverloop::nav
