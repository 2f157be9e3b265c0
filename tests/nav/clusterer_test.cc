#include "nav/clusterer.h"

#include <gtest/gtest.h>

namespace roverloop::nav {
namespace {

std::vector<cv::Point2f> blobs(const std::vector<cv::Point2f>& centres, int per, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0.f, 3.f);
  std::vector<cv::Point2f> pts;
  for (int i = 0; i < per; ++i)
    for (const cv::Point2f& c : centres) pts.push_back(c + cv::Point2f(n(rng), n(rng)));
  return pts;
}

TEST(Clusterer, SeparatesWellSeparatedGroups) {
  const std::vector<cv::Point2f> centres = {{30, 30},   {300, 40}, {60, 250}, {320, 260},
                                            {170, 140}, {170, 30}, {30, 140}, {320, 150}};
  const auto pts = blobs(centres, 18, 1);
  Clusterer k(ClusterParams{});
  std::mt19937_64 rng(42);
  ClusterResult r;
  k.cluster(pts, rng, r);
  ASSERT_EQ(r.centroids.size(), 8u);
  for (const cv::Point2f& c : centres) {
    double best = 1e9;
    for (const cv::Point2f& m : r.centroids) best = std::min(best, cv::norm(m - c));
    EXPECT_LT(best, 3.0) << c;
  }
  for (int m : r.members) EXPECT_EQ(m, 18);
}

TEST(Clusterer, SameSeedSameGroupingAndFewPoints) {
  const auto pts = blobs({{50, 50}, {200, 100}, {100, 200}}, 20, 2);
  Clusterer k(ClusterParams{});
  ClusterResult a, b;
  std::mt19937_64 r1(7), r2(7);
  k.cluster(pts, r1, a);
  k.cluster(pts, r2, b);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.compactness, b.compactness);

  ClusterResult few;
  k.cluster({{1, 1}, {5, 5}, {9, 9}}, r1, few);
  EXPECT_EQ(few.centroids.size(), 3u);
  EXPECT_DOUBLE_EQ(few.compactness, 0.0);
  k.cluster({}, r1, few);
  EXPECT_TRUE(few.centroids.empty());
}

}  // namespace
}  // namespace roverloop::nav
