#include "nav/clusterer.h"

#include <limits>

namespace roverloop::nav {

Clusterer::Clusterer(const ClusterParams& params) : p_(params) {}

void Clusterer::reserve(size_t points, size_t k, ClusterResult& out) {
  nearest_d2_.reserve(points);
  sums_.reserve(k);
  out.centroids.reserve(k);
  out.members.reserve(k);
  out.labels.reserve(points);
}

static float dist2(cv::Point2f a, cv::Point2f b) {
  const cv::Point2f d = a - b;
  return d.x * d.x + d.y * d.y;
}

void Clusterer::cluster(const std::vector<cv::Point2f>& points, std::mt19937_64& rng,
                        ClusterResult& out) {
  const int n = static_cast<int>(points.size());
  const int k = std::min(p_.clusters, n);
  out.centroids.clear();
  out.members.assign(k, 0);
  out.labels.assign(n, 0);
  out.iterations = 0;
  out.compactness = 0.0;
  if (k == 0) return;

  // seeding: one random point, then repeatedly the point farthest from all chosen centroids
  const auto first = static_cast<int>(rng() % static_cast<uint64_t>(n));
  out.centroids.push_back(points[first]);
  nearest_d2_.assign(n, std::numeric_limits<float>::max());
  while (static_cast<int>(out.centroids.size()) < k) {
    const cv::Point2f last = out.centroids.back();
    int far = 0;
    float far_d2 = -1.f;
    for (int i = 0; i < n; ++i) {
      nearest_d2_[i] = std::min(nearest_d2_[i], dist2(points[i], last));
      if (nearest_d2_[i] > far_d2) {
        far_d2 = nearest_d2_[i];
        far = i;
      }
    }
    out.centroids.push_back(points[far]);
  }

  // Lloyd iterations until no label changes
  sums_.resize(k);
  for (int it = 0; it < p_.max_iterations; ++it) {
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      int best = 0;
      float best_d2 = std::numeric_limits<float>::max();
      for (int c = 0; c < k; ++c) {
        const float d2 = dist2(points[i], out.centroids[c]);
        if (d2 < best_d2) {
          best_d2 = d2;
          best = c;
        }
      }
      if (it == 0 || out.labels[i] != best) changed = true;
      out.labels[i] = best;
    }
    out.iterations = it + 1;
    std::fill(sums_.begin(), sums_.end(), cv::Point2d(0, 0));
    std::fill(out.members.begin(), out.members.end(), 0);
    for (int i = 0; i < n; ++i) {
      sums_[out.labels[i]] += cv::Point2d(points[i].x, points[i].y);
      ++out.members[out.labels[i]];
    }
    for (int c = 0; c < k; ++c)
      if (out.members[c] > 0)  // an emptied cluster keeps its centroid
        out.centroids[c] = cv::Point2f(static_cast<float>(sums_[c].x / out.members[c]),
                                       static_cast<float>(sums_[c].y / out.members[c]));
    if (!changed) break;
  }
  for (int i = 0; i < n; ++i) out.compactness += dist2(points[i], out.centroids[out.labels[i]]);
}

}  // namespace roverloop::nav
