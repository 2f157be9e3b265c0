#include "nav/pyramid_lk.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "nav/corner_detector.h"
#include "tools/synthetic.h"

namespace roverloop::nav {
namespace {

struct Tracked {
  int ok = 0;
  double max_error_px = 0;
};

// An exact sub-pixel shift: a texture at 4x resolution, cropped at an integer offset and
// area-averaged down, so the two frames are the same band-limited image shifted by `shift`
// (a multiple of 1/4 px). Interpolating a frame instead would blur it and bias the answer.
cv::Mat shifted_view(const cv::Mat& tex4, cv::Point2d shift) {
  const cv::Rect roi(static_cast<int>(std::lround(-4 * shift.x)) + 200,
                     static_cast<int>(std::lround(-4 * shift.y)) + 200, 4 * 352, 4 * 280);
  cv::Mat out;
  cv::resize(tex4(roi), out, cv::Size(352, 280), 0, 0, cv::INTER_AREA);
  return out;
}

Tracked track_shift(cv::Point2d shift, const LkParams& p) {
  static const cv::Mat tex4 = synth::texture({4 * 352 + 400, 4 * 280 + 400}, 3);
  const cv::Mat a = shifted_view(tex4, {0, 0});
  const cv::Mat b = shifted_view(tex4, shift);
  CornerDetector det(CornerParams{});
  CornerResult cr;
  det.detect(a, cr);
  Pyramid pa, pb;
  pa.build(a, p.max_level);
  pb.build(b, p.max_level);
  PyramidLk lk(p);
  std::vector<cv::Point2f> to;
  std::vector<TrackStatus> st;
  std::vector<float> err;
  lk.track(pa, pb, cr.corners, to, st, err);
  Tracked t;
  // the mirrored border is not the true scene: judge accuracy where the window sees none of it
  const float margin = static_cast<float>(p.window_px + std::hypot(shift.x, shift.y));
  auto inner = [&](cv::Point2f q) {
    return q.x > margin && q.y > margin && q.x < 352 - margin && q.y < 280 - margin;
  };
  for (size_t i = 0; i < to.size(); ++i) {
    if (st[i] != TrackStatus::kOk || !inner(cr.corners[i])) continue;
    ++t.ok;
    const cv::Point2d e = cv::Point2d(to[i] - cr.corners[i]) - shift;
    t.max_error_px = std::max(t.max_error_px, std::hypot(e.x, e.y));
  }
  return t;
}

TEST(PyramidLk, SubpixelTranslationWithinATenthOfAPixel) {
  const Tracked t = track_shift({1.25, -0.75}, LkParams{});
  EXPECT_GT(t.ok, 100);
  EXPECT_LT(t.max_error_px, 0.1);
}

TEST(PyramidLk, LargeTranslationNeedsThePyramid) {
  LkParams p;
  const Tracked t = track_shift({9.5, 6.25}, p);
  EXPECT_GT(t.ok, 80);
  EXPECT_LT(t.max_error_px, 0.1);
  p.max_level = 0;  // without levels a 13 px window cannot reach an 11 px motion
  const Tracked flat = track_shift({9.5, 6.25}, p);
  EXPECT_LT(flat.ok, t.ok / 2);
}

TEST(PyramidLk, ReportsFeaturesLeavingTheImageAndUntexturedWindows) {
  PyramidLk lk(LkParams{});
  std::vector<cv::Point2f> to;
  std::vector<TrackStatus> st;
  std::vector<float> err;
  const cv::Mat flat(120, 160, CV_8U, cv::Scalar(100));
  Pyramid pa, pb;
  pa.build(flat, 2);
  pb.build(flat, 2);
  lk.track(pa, pb, {{80, 60}}, to, st, err);
  EXPECT_EQ(st[0], TrackStatus::kNoTexture);

  // a textured view moving 6 px left: a feature 3 px from the left edge leaves the image
  const cv::Mat tex = synth::texture({400, 300}, 12);
  pa.build(synth::translated(tex, {160, 120}, {0, 0}), 2);
  pb.build(synth::translated(tex, {160, 120}, {-6, 0}), 2);
  lk.track(pa, pb, {{3, 60}, {80, 60}}, to, st, err);
  EXPECT_EQ(st[0], TrackStatus::kOutOfImage);
  EXPECT_EQ(st[1], TrackStatus::kOk);
  EXPECT_NEAR(to[1].x, 74.0, 0.2);
}

// The padded border must be OpenCV's reflect-101 of the inside for every image size, down to a
// single pixel (where mirroring step by step never ends).
TEST(Pyramid, BorderIsReflect101ForImagesOneToThreePixelsAcross) {
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(1, 50), cv::Size(50, 1), cv::Size(2, 1),
                              cv::Size(3, 2), cv::Size(2, 3)}) {
    SCOPED_TRACE(std::to_string(size.width) + "x" + std::to_string(size.height));
    cv::Mat gray(size, CV_8U);
    cv::randu(gray, 0, 255);
    Pyramid p;
    p.build(gray, LkParams{}.max_level);
    ASSERT_EQ(p.levels(), 1);
    cv::Mat expected;
    cv::copyMakeBorder(gray, expected, Pyramid::kPad, Pyramid::kPad, Pyramid::kPad, Pyramid::kPad,
                       cv::BORDER_REFLECT_101);
    expected.convertTo(expected, CV_32F);
    EXPECT_EQ(cv::norm(p.image(0), expected.t(), cv::NORM_INF), 0.0);  // stored transposed
  }
}

// Tracking in an image too small for any window is "out of image", not a crash.
TEST(PyramidLk, OnePixelImagesTrackNothing) {
  const cv::Mat a(1, 50, CV_8U, cv::Scalar(10)), b(1, 50, CV_8U, cv::Scalar(20));
  Pyramid pa, pb;
  pa.build(a, 3);
  pb.build(b, 3);
  PyramidLk lk(LkParams{});
  std::vector<cv::Point2f> to;
  std::vector<TrackStatus> st;
  std::vector<float> err;
  lk.track(pa, pb, {{0, 0}, {25, 0}}, to, st, err);
  ASSERT_EQ(st.size(), 2u);
  for (TrackStatus s : st) EXPECT_NE(s, TrackStatus::kOk);
}

}  // namespace
}  // namespace roverloop::nav
