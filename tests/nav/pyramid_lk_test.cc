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

// The tracker as plain row-by-row loops over upright images: each window row summed column by
// column in float, the rows in double. The tracker keeps exactly these roundings (its lanes
// sum four rows at once), so that its tracks are these, bit for bit.
struct Upright {
  std::vector<cv::Mat> img, gx, gy;
};

// the pyramid's levels set upright again (they are stored transposed)
Upright upright(const Pyramid& p) {
  Upright u;
  for (int l = 0; l < p.levels(); ++l) {
    u.img.push_back(p.image(l).t());
    u.gx.push_back(p.grad_x(l).t());
    u.gy.push_back(p.grad_y(l).t());
  }
  return u;
}

float sample(const cv::Mat& m, int x, int y, float ax, float ay, int i) {
  const float *r0 = m.ptr<float>(y), *r1 = m.ptr<float>(y + 1);
  return (1 - ax) * (1 - ay) * r0[x + i] + ax * (1 - ay) * r0[x + i + 1] +
         (1 - ax) * ay * r1[x + i] + ax * ay * r1[x + i + 1];
}

void reference_track(const Upright& I, const Upright& J, const LkParams& p, cv::Point2f from,
                     cv::Point2f& to, TrackStatus& status, float& error) {
  const int pad = Pyramid::kPad, r = p.window_px / 2, side = 2 * r + 1, area = side * side;
  const int top = static_cast<int>(I.img.size()) - 1;
  std::vector<float> t(area), tx(area), ty(area);
  cv::Point2f g = (to - from) * (1.f / static_cast<float>(1 << top));
  TrackStatus st = TrackStatus::kOk;
  float err = 0.f;
  for (int level = top; level >= 0; --level) {
    const int w = I.img[level].cols, h = I.img[level].rows;
    const cv::Point2f q0 = from * (1.f / static_cast<float>(1 << level)) + cv::Point2f(pad, pad);
    const int px = static_cast<int>(std::floor(q0.x)), py = static_cast<int>(std::floor(q0.y));
    const float ax = q0.x - static_cast<float>(px), ay = q0.y - static_cast<float>(py);
    if (!(px - r >= 1 && py - r >= 1 && px + r + 2 < w && py + r + 2 < h)) {
      if (level == 0) st = TrackStatus::kOutOfImage;
      if (level > 0) g *= 2.f;
      continue;
    }
    double gxx = 0, gxy = 0, gyy = 0;
    for (int j = 0; j < side; ++j) {
      float sxx = 0, sxy = 0, syy = 0;
      for (int i = 0; i < side; ++i) {
        const int k = j * side + i;
        t[k] = sample(I.img[level], px - r, py - r + j, ax, ay, i);
        tx[k] = sample(I.gx[level], px - r, py - r + j, ax, ay, i);
        ty[k] = sample(I.gy[level], px - r, py - r + j, ax, ay, i);
        sxx += tx[k] * tx[k];
        sxy += tx[k] * ty[k];
        syy += ty[k] * ty[k];
      }
      gxx += sxx;
      gxy += sxy;
      gyy += syy;
    }
    const double det = gxx * gyy - gxy * gxy;
    const double min_eig =
        (0.5 * (gxx + gyy) - std::sqrt(0.25 * (gxx - gyy) * (gxx - gyy) + gxy * gxy)) / area;
    if (min_eig < p.min_eigen || det <= 0) {
      if (level == 0) st = TrackStatus::kNoTexture;
      if (level > 0) g *= 2.f;
      continue;
    }
    cv::Point2f d(0.f, 0.f);
    bool inside = true;
    for (int it = 0; it < p.max_iterations; ++it) {
      const cv::Point2f q = q0 + g + d;
      const int qx = static_cast<int>(std::floor(q.x)), qy = static_cast<int>(std::floor(q.y));
      const float bx = q.x - static_cast<float>(qx), by = q.y - static_cast<float>(qy);
      if (qx - r < 0 || qy - r < 0 || qx + r + 1 >= w || qy + r + 1 >= h) {
        inside = false;
        break;
      }
      double b1 = 0, b2 = 0, abs_sum = 0;
      for (int j = 0; j < side; ++j) {
        float s1 = 0, s2 = 0, sa = 0;
        for (int i = 0; i < side; ++i) {
          const int k = j * side + i;
          const float e = t[k] - sample(J.img[level], qx - r, qy - r + j, bx, by, i);
          s1 += tx[k] * e;
          s2 += ty[k] * e;
          sa += std::fabs(e);
        }
        b1 += s1;
        b2 += s2;
        abs_sum += sa;
      }
      err = static_cast<float>(abs_sum / area);
      const cv::Point2f delta(static_cast<float>((gyy * b1 - gxy * b2) * (1.0 / det)),
                              static_cast<float>((gxx * b2 - gxy * b1) * (1.0 / det)));
      d += delta;
      if (delta.x * delta.x + delta.y * delta.y < static_cast<float>(p.epsilon_px * p.epsilon_px))
        break;
    }
    if (!inside) {
      if (level == 0) st = TrackStatus::kOutOfImage;
      if (level > 0) g *= 2.f;
      continue;
    }
    g = level > 0 ? (g + d) * 2.f : g + d;
  }
  to = from + g;
  const cv::Size full(I.img[0].cols - 2 * pad, I.img[0].rows - 2 * pad);
  if (st == TrackStatus::kOk &&
      (to.x < 0 || to.y < 0 || to.x > static_cast<float>(full.width - 1) ||
       to.y > static_cast<float>(full.height - 1)))
    st = TrackStatus::kOutOfImage;
  if (st == TrackStatus::kOk && err > static_cast<float>(p.max_error)) st = TrackStatus::kHighError;
  status = st;
  error = err;
}

TEST(PyramidLk, TracksAreThoseOfRowByRowSumsBitForBit) {
  const cv::Mat tex = synth::texture({420, 340}, 7);
  const cv::Mat a = synth::translated(tex, {352, 280}, {0, 0});
  const cv::Mat b = synth::translated(tex, {352, 280}, {2.3, -1.6});
  Pyramid pa, pb;
  pa.build(a, 3);
  pb.build(b, 3);
  const Upright ua = upright(pa), ub = upright(pb);
  // features all over the image, its edges and corners included
  std::vector<cv::Point2f> from;
  cv::RNG rng(3);
  for (int i = 0; i < 120; ++i)
    from.emplace_back(rng.uniform(-2.f, 353.f), rng.uniform(-2.f, 281.f));
  for (const cv::Point2f c : {cv::Point2f(0, 0), cv::Point2f(351, 279), cv::Point2f(351, 0),
                              cv::Point2f(0, 279), cv::Point2f(175.5f, 279)})
    from.push_back(c);
  for (const int window : {3, 7, 13, 21, 41}) {
    SCOPED_TRACE("window " + std::to_string(window));
    LkParams p;
    p.window_px = window;
    PyramidLk lk(p);
    std::vector<cv::Point2f> to;
    std::vector<TrackStatus> st;
    std::vector<float> err;
    lk.track(pa, pb, from, to, st, err);
    int ok = 0;
    for (size_t k = 0; k < from.size(); ++k) {
      cv::Point2f rto = from[k];
      TrackStatus rst;
      float rerr;
      reference_track(ua, ub, p, from[k], rto, rst, rerr);
      EXPECT_EQ(st[k], rst) << k;
      EXPECT_EQ(to[k].x, rto.x) << k;
      EXPECT_EQ(to[k].y, rto.y) << k;
      EXPECT_EQ(err[k], rerr) << k;
      ok += st[k] == TrackStatus::kOk;
    }
    EXPECT_GT(ok, 60);
  }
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
