#include "nav/corner_detector.h"

#include <gtest/gtest.h>

#include <cstring>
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

// The response as plain loops: Sobel products, running column sums down the image and a running
// row sum across each row. The detector works on several pixels at once in vector lanes, each
// with these roundings, so its map is this one bit for bit (for heights that leave 1 to 4 rows in
// the last block of four, and widths that leave a tail of pixels after the vectors).
TEST(CornerDetector, ResponseIsThatOfRowByRowSumsBitForBit) {
  for (const int width : {120, 123})
    for (const int height : {90, 91, 92, 93}) {
      for (const int window : {3, 5, 7}) {
        SCOPED_TRACE(std::to_string(width) + " x " + std::to_string(height) + ", window " +
                     std::to_string(window));
        const cv::Mat img = synth::texture({width, height}, 5);
        CornerParams p;
        p.window_px = window;
        CornerDetector det(p);
        CornerResult res;
        det.detect(img, res);
        const int w = img.cols, h = img.rows, r = window / 2;
        cv::Mat xx(h, w, CV_32F, 0.f), xy(h, w, CV_32F, 0.f), yy(h, w, CV_32F, 0.f);
        constexpr float k = 1.f / (8.f * 255.f);
        for (int y = 1; y < h - 1; ++y)
          for (int x = 1; x < w - 1; ++x) {
            auto at = [&](int dy, int dx) {
              return static_cast<int>(img.at<uchar>(y + dy, x + dx));
            };
            const int gx =
                (at(-1, 1) - at(-1, -1)) + 2 * (at(0, 1) - at(0, -1)) + (at(1, 1) - at(1, -1));
            const int gy =
                (at(1, -1) - at(-1, -1)) + 2 * (at(1, 0) - at(-1, 0)) + (at(1, 1) - at(-1, 1));
            const float fx = static_cast<float>(gx) * k, fy = static_cast<float>(gy) * k;
            xx.at<float>(y, x) = fx * fx;
            xy.at<float>(y, x) = fx * fy;
            yy.at<float>(y, x) = fy * fy;
          }
        std::vector<float> cxx(w, 0.f), cxy(w, 0.f), cyy(w, 0.f);
        for (int y = 0; y < 2 * r; ++y)
          for (int x = 0; x < w; ++x) {
            cxx[x] += xx.at<float>(y, x);
            cxy[x] += xy.at<float>(y, x);
            cyy[x] += yy.at<float>(y, x);
          }
        cv::Mat eig(h, w, CV_32F, 0.f);
        for (int y = r; y < h - r; ++y) {
          for (int x = 0; x < w; ++x) {
            cxx[x] += xx.at<float>(y + r, x);
            cxy[x] += xy.at<float>(y + r, x);
            cyy[x] += yy.at<float>(y + r, x);
          }
          float sxx = 0.f, sxy = 0.f, syy = 0.f;
          for (int x = 0; x < 2 * r; ++x) {
            sxx += cxx[x];
            sxy += cxy[x];
            syy += cyy[x];
          }
          for (int x = r; x < w - r; ++x) {
            sxx += cxx[x + r];
            sxy += cxy[x + r];
            syy += cyy[x + r];
            const float half_tr = 0.5f * (sxx + syy), half_diff = 0.5f * (sxx - syy);
            eig.at<float>(y, x) = half_tr - std::sqrt(half_diff * half_diff + sxy * sxy);
            sxx -= cxx[x - r];
            sxy -= cxy[x - r];
            syy -= cyy[x - r];
          }
          for (int x = 0; x < w; ++x) {
            cxx[x] -= xx.at<float>(y - r, x);
            cxy[x] -= xy.at<float>(y - r, x);
            cyy[x] -= yy.at<float>(y - r, x);
          }
        }
        // equal as bits (NORM_INF of the difference would forgive a rounding)
        ASSERT_EQ(det.response().size(), eig.size());
        EXPECT_EQ(std::memcmp(det.response().data, eig.data, eig.total() * sizeof(float)), 0);
      }
    }
}

// The selection from the response as plain loops: the strongest response inside the border, the
// threshold, the 3x3 maxima (non-strict up and left, strict down and right), strongest first, and
// the greedy spacing. The detector compares four pixels at a time; its corners are these.
TEST(CornerDetector, SelectionIsThatOfPlainLoops) {
  for (const int width : {352, 123}) {
    SCOPED_TRACE(std::to_string(width) + " px wide");
    const cv::Mat img = synth::texture({width, 97}, 9);
    CornerParams p;
    p.max_corners = 5000;
    CornerDetector det(p);
    CornerResult res;
    det.detect(img, res);
    const cv::Mat& e = det.response();
    const int w = e.cols, h = e.rows, border = p.border_px;
    float max_v = 0.f;
    for (int y = border; y < h - border; ++y)
      for (int x = border; x < w - border; ++x) max_v = std::max(max_v, e.at<float>(y, x));
    EXPECT_EQ(res.max_response, max_v);
    const float thr = std::max(static_cast<float>(p.noise_threshold),
                               static_cast<float>(p.quality_level) * max_v);
    std::vector<std::pair<float, int>> peaks;
    for (int y = border; y < h - border; ++y)
      for (int x = border; x < w - border; ++x) {
        const float v = e.at<float>(y, x);
        auto at = [&](int dy, int dx) { return e.at<float>(y + dy, x + dx); };
        if (v >= thr && v >= at(-1, -1) && v >= at(-1, 0) && v >= at(-1, 1) && v >= at(0, -1) &&
            v > at(0, 1) && v > at(1, -1) && v > at(1, 0) && v > at(1, 1))
          peaks.push_back({-v, y * w + x});
      }
    std::sort(peaks.begin(), peaks.end());
    std::vector<cv::Point2f> kept;
    for (const auto& [v, i] : peaks) {
      const cv::Point2f q(static_cast<float>(i % w), static_cast<float>(i / w));
      bool free = true;
      for (const cv::Point2f& k : kept) {
        const cv::Point2f d = k - q;
        free = free && d.x * d.x + d.y * d.y >= p.min_distance_px * p.min_distance_px;
      }
      if (free) kept.push_back(q);
    }
    ASSERT_GT(kept.size(), 20u);
    EXPECT_EQ(res.corners, kept);
  }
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
