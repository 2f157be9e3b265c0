#include "nav/corner_detector.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "tools/synthetic.h"

namespace roverloop::nav {
namespace {

TEST(CornerDetector, FindsTheCornersOfASquare) {
  cv::Mat img(100, 100, CV_8U, cv::Scalar(20));
  cv::rectangle(img, cv::Rect(30, 40, 30, 20), cv::Scalar(220), cv::FILLED);
  CornerParams p;
  p.max_corners = 4;
  CornerDetector det(p);
  CornerResult r;
  det.detect(img, r);
  ASSERT_EQ(r.corners.size(), 4u);
  // every true corner (pixel centres 30/59 x 40/59) has a detection within 2 px
  for (cv::Point2f c :
       {cv::Point2f(30, 40), cv::Point2f(59, 40), cv::Point2f(30, 59), cv::Point2f(59, 59)}) {
    double best = 1e9;
    for (const cv::Point2f& d : r.corners) best = std::min(best, cv::norm(d - c));
    EXPECT_LT(best, 2.0) << c;
  }
}

TEST(CornerDetector, RespectsMaxCornersSpacingAndOrder) {
  const cv::Mat img = synth::texture({352, 280}, 5);
  CornerParams p;
  CornerDetector det(p);
  CornerResult r;
  det.detect(img, r);
  ASSERT_EQ(static_cast<int>(r.corners.size()), p.max_corners);
  for (size_t i = 1; i < r.strength.size(); ++i) EXPECT_GE(r.strength[i - 1], r.strength[i]);
  for (size_t i = 0; i < r.corners.size(); ++i) {
    EXPECT_GE(r.strength[i], p.quality_level * r.max_response);
    EXPECT_GE(r.corners[i].x, p.border_px);
    EXPECT_LT(r.corners[i].x, 352 - p.border_px);
    for (size_t j = 0; j < i; ++j)
      EXPECT_GE(cv::norm(r.corners[i] - r.corners[j]), p.min_distance_px);
  }
}

TEST(CornerDetector, KeepsAwayFromGivenPointsAndLimitsNewOnes) {
  const cv::Mat img = synth::texture({352, 280}, 6);
  CornerDetector det(CornerParams{});
  CornerResult all, top;
  det.detect(img, all);
  std::vector<cv::Point2f> keep(all.corners.begin(), all.corners.begin() + 50);
  det.detect(img, top, keep, 30);
  EXPECT_EQ(top.corners.size(), 30u);
  for (const cv::Point2f& c : top.corners)
    for (const cv::Point2f& k : keep) EXPECT_GE(cv::norm(c - k), 6.0);
}

TEST(CornerDetector, MatchesOpenCvsMinEigenvalueMap) {
  const cv::Mat img = synth::texture({120, 90}, 7);
  CornerDetector det(CornerParams{});
  CornerResult r;
  det.detect(img, r);
  cv::Mat ref;
  cv::cornerMinEigenVal(img, ref, 3, 3);
  // OpenCV's map is for 0..255 grey with the Sobel scale 1/(8*255)... per its docs the
  // derivatives are scaled by 1/(4*255*ksize) equivalently; compare shapes by correlation
  cv::Mat ours = det.response()(cv::Rect(10, 10, 100, 70)), theirs = ref(cv::Rect(10, 10, 100, 70));
  cv::Mat a, b;
  ours.convertTo(a, CV_64F);
  theirs.convertTo(b, CV_64F);
  const cv::Scalar ma = cv::mean(a), mb = cv::mean(b);
  a -= ma;
  b -= mb;
  const double corr = a.dot(b) / std::sqrt(a.dot(a) * b.dot(b));
  EXPECT_GT(corr, 0.999);
}

TEST(CornerDetector, UniformAndBlackImagesGiveNoCorners) {
  CornerDetector det(CornerParams{});
  CornerResult r;
  det.detect(cv::Mat(280, 352, CV_8U, cv::Scalar(0)), r);
  EXPECT_TRUE(r.corners.empty());
  det.detect(cv::Mat(280, 352, CV_8U, cv::Scalar(128)), r);
  EXPECT_TRUE(r.corners.empty());
  det.detect(cv::Mat(10, 10, CV_8U, cv::Scalar(128)), r);  // smaller than the borders
  EXPECT_TRUE(r.corners.empty());
}

TEST(CornerDetector, ItsCheckRejectsBadParametersByName) {
  CornerParams p;
  EXPECT_NO_THROW(check(p));
  p.window_px = 4;
  EXPECT_THROW(check(p), std::invalid_argument);
  p = CornerParams{};
  p.quality_level = 2.0;
  try {
    check(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("corners.quality_level"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace roverloop::nav
