// k-means grouping of feature positions into entities (the paper's "objects").
//
// Own implementation instead of cv::kmeans, which draws its start from OpenCV's global RNG:
// here the start is one seeded draw (the navigator owns the generator) followed by
// farthest-point seeding, so the centroids start spread apart as the paper asks, and the same
// input and seed always give the same grouping. No allocation after the first call of a size.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "config/fields.h"

namespace roverloop::nav {

struct ClusterParams {
  int clusters = 8;         // the paper's value
  int max_iterations = 20;  // Lloyd iterations at most; stops earlier when no label changes
};

template <class V>
void visit_fields(ClusterParams& p, V& v) {
  v.field({"clusters", 1, 64, "", "number of entities k (paper: 8)"}, p.clusters);
  v.field({"max_iterations", 1, 1000, "", "Lloyd iterations at most"}, p.max_iterations);
}

struct ClusterResult {
  std::vector<cv::Point2f> centroids;  // size k_used
  std::vector<int> members;            // member count per centroid
  std::vector<int> labels;             // per input point, index into centroids
  int iterations = 0;
  double compactness = 0.0;  // sum of squared distances to the centroid, px^2
};

class Clusterer {
 public:
  // The parameters must pass config::check_ranges(params, "clusters") (the navigator checks all of
  // its parameters once).
  explicit Clusterer(const ClusterParams& params);

  // Groups `points` into min(k, points.size()) clusters. `rng` supplies the first centroid.
  void cluster(const std::vector<cv::Point2f>& points, std::mt19937_64& rng, ClusterResult& out);
  // Sizes the buffers for up to `points` points, so that later calls allocate nothing.
  void reserve(size_t points, size_t k, ClusterResult& out);

 private:
  ClusterParams p_;
  std::vector<float> nearest_d2_;
  std::vector<cv::Point2d> sums_;
};

}  // namespace roverloop::nav
