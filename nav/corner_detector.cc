#include "nav/corner_detector.h"

#include <xmmintrin.h>

#include <algorithm>
#include <cmath>

namespace roverloop::nav {

void check(const CornerParams& p, const std::string& prefix) {
  config::check_ranges(p, prefix);
  check_rules(p, prefix);
}

void check_rules(const CornerParams& p, const std::string& prefix) {
  if (p.window_px % 2 == 0)
    throw std::invalid_argument(prefix + ".window_px = " + std::to_string(p.window_px) +
                                " must be odd");
}

CornerDetector::CornerDetector(const CornerParams& params) : p_(params) {}

void CornerDetector::reserve(size_t max_new, CornerResult& out) {
  out.corners.reserve(max_new);
  out.strength.reserve(max_new);
}

void CornerDetector::eigen_map(const cv::Mat& gray) {
  const int w = gray.cols, h = gray.rows;
  // strict 3x3 maxima are at most one pixel in four: the candidate list never grows again
  candidates_.reserve(static_cast<size_t>(w) * h / 4 + 1);
  ixx_.create(h, w, CV_32F);
  ixy_.create(h, w, CV_32F);
  iyy_.create(h, w, CV_32F);
  eig_.create(h, w, CV_32F);
  gradient_products(gray);
  min_eigenvalues(w, h);
}

// Sobel 3x3 gradients, scaled so a step of 1 (grey/255) per pixel gives 1, as the products
// Ix^2, IxIy, Iy^2 (zero on the border rows and columns).
void CornerDetector::gradient_products(const cv::Mat& gray) {
  const int w = gray.cols, h = gray.rows;
  constexpr float k = 1.f / (8.f * 255.f);
  for (int y = 0; y < h; ++y) {
    float* xx = ixx_.ptr<float>(y);
    float* xy = ixy_.ptr<float>(y);
    float* yy = iyy_.ptr<float>(y);
    if (y == 0 || y == h - 1) {
      std::fill(xx, xx + w, 0.f);
      std::fill(xy, xy + w, 0.f);
      std::fill(yy, yy + w, 0.f);
      continue;
    }
    const uchar* a = gray.ptr<uchar>(y - 1);
    const uchar* b = gray.ptr<uchar>(y);
    const uchar* c = gray.ptr<uchar>(y + 1);
    xx[0] = xy[0] = yy[0] = 0.f;
    xx[w - 1] = xy[w - 1] = yy[w - 1] = 0.f;
    for (int x = 1; x < w - 1; ++x) {
      const int gx = (a[x + 1] - a[x - 1]) + 2 * (b[x + 1] - b[x - 1]) + (c[x + 1] - c[x - 1]);
      const int gy = (c[x - 1] - a[x - 1]) + 2 * (c[x] - a[x]) + (c[x + 1] - a[x + 1]);
      const float fx = static_cast<float>(gx) * k, fy = static_cast<float>(gy) * k;
      xx[x] = fx * fx;
      xy[x] = fx * fy;
      yy[x] = fy * fy;
    }
  }
}

// The smaller eigenvalue of the structure tensor summed over the window, at every pixel. Box
// sums: running column sums down the image, a running row sum across. The running row sums of
// four rows at a time go in the four lanes of a vector, each lane adding and subtracting the
// columns in the order a row by itself would, so that every sum is rounded as in a row loop.
void CornerDetector::min_eigenvalues(int w, int h) {
  const int r = p_.window_px / 2;
  constexpr int kLanes = 4;
  col_xx_.assign(w, 0.f);
  col_xy_.assign(w, 0.f);
  col_yy_.assign(w, 0.f);
  // the column sums of four rows, interleaved: element x * 4 + lane
  lanes_xx_.assign(static_cast<size_t>(w) * kLanes, 0.f);
  lanes_xy_.assign(static_cast<size_t>(w) * kLanes, 0.f);
  lanes_yy_.assign(static_cast<size_t>(w) * kLanes, 0.f);
  for (int y = 0; y < 2 * r; ++y) {
    for (int x = 0; x < w; ++x) {
      col_xx_[x] += ixx_.at<float>(y, x);
      col_xy_[x] += ixy_.at<float>(y, x);
      col_yy_[x] += iyy_.at<float>(y, x);
    }
  }
  for (int y = 0; y < h; ++y) std::fill(eig_.ptr<float>(y), eig_.ptr<float>(y) + w, 0.f);
  const __m128 half = _mm_set1_ps(0.5f);
  for (int y0 = r; y0 < h - r; y0 += kLanes) {
    const int rows = std::min(kLanes, h - r - y0);
    for (int l = 0; l < rows; ++l) {
      const int y = y0 + l;
      const float* axx = ixx_.ptr<float>(y + r);
      const float* axy = ixy_.ptr<float>(y + r);
      const float* ayy = iyy_.ptr<float>(y + r);
      for (int x = 0; x < w; ++x) {
        col_xx_[x] += axx[x];
        col_xy_[x] += axy[x];
        col_yy_[x] += ayy[x];
      }
      for (int x = 0; x < w; ++x) {
        lanes_xx_[x * kLanes + l] = col_xx_[x];
        lanes_xy_[x * kLanes + l] = col_xy_[x];
        lanes_yy_[x * kLanes + l] = col_yy_[x];
      }
      const float* rxx = ixx_.ptr<float>(y - r);
      const float* rxy = ixy_.ptr<float>(y - r);
      const float* ryy = iyy_.ptr<float>(y - r);
      for (int x = 0; x < w; ++x) {
        col_xx_[x] -= rxx[x];
        col_xy_[x] -= rxy[x];
        col_yy_[x] -= ryy[x];
      }
    }
    // lanes past the last row hold the previous block's sums and are not stored
    const float* cxx = lanes_xx_.data();
    const float* cxy = lanes_xy_.data();
    const float* cyy = lanes_yy_.data();
    __m128 sxx = _mm_setzero_ps(), sxy = _mm_setzero_ps(), syy = _mm_setzero_ps();
    for (int x = 0; x < 2 * r; ++x) {
      sxx = _mm_add_ps(sxx, _mm_loadu_ps(cxx + x * kLanes));
      sxy = _mm_add_ps(sxy, _mm_loadu_ps(cxy + x * kLanes));
      syy = _mm_add_ps(syy, _mm_loadu_ps(cyy + x * kLanes));
    }
    float* e[kLanes];
    for (int l = 0; l < kLanes; ++l) e[l] = eig_.ptr<float>(y0 + std::min(l, rows - 1));
    for (int x = r; x < w - r; ++x) {
      sxx = _mm_add_ps(sxx, _mm_loadu_ps(cxx + (x + r) * kLanes));
      sxy = _mm_add_ps(sxy, _mm_loadu_ps(cxy + (x + r) * kLanes));
      syy = _mm_add_ps(syy, _mm_loadu_ps(cyy + (x + r) * kLanes));
      // smaller root of det(M - lambda I) = 0
      const __m128 half_tr = _mm_mul_ps(half, _mm_add_ps(sxx, syy));
      const __m128 half_diff = _mm_mul_ps(half, _mm_sub_ps(sxx, syy));
      const __m128 root =
          _mm_sqrt_ps(_mm_add_ps(_mm_mul_ps(half_diff, half_diff), _mm_mul_ps(sxy, sxy)));
      alignas(16) float v[kLanes];
      _mm_store_ps(v, _mm_sub_ps(half_tr, root));
      for (int l = rows - 1; l >= 0; --l) e[l][x] = v[l];
      sxx = _mm_sub_ps(sxx, _mm_loadu_ps(cxx + (x - r) * kLanes));
      sxy = _mm_sub_ps(sxy, _mm_loadu_ps(cxy + (x - r) * kLanes));
      syy = _mm_sub_ps(syy, _mm_loadu_ps(cyy + (x - r) * kLanes));
    }
  }
}

void CornerDetector::detect(const cv::Mat& gray, CornerResult& out,
                            const std::vector<cv::Point2f>& keep_away, int max_new) {
  CV_Assert(gray.type() == CV_8UC1);
  out.corners.clear();
  out.strength.clear();
  out.max_response = 0.f;
  out.threshold = 0.f;
  const int w = gray.cols, h = gray.rows;
  const int border = std::max(p_.border_px, p_.window_px / 2 + 1);
  if (w <= 2 * border + 2 || h <= 2 * border + 2) return;
  eigen_map(gray);

  float max_v = 0.f;
  for (int y = border; y < h - border; ++y) {
    const float* e = eig_.ptr<float>(y);
    for (int x = border; x < w - border; ++x) max_v = std::max(max_v, e[x]);
  }
  const float thr = std::max(static_cast<float>(p_.noise_threshold),
                             static_cast<float>(p_.quality_level) * max_v);
  out.max_response = max_v;
  out.threshold = thr;
  if (max_v <= 0.f || max_v < static_cast<float>(p_.noise_threshold)) return;

  // local maxima over 3x3 that pass the threshold
  candidates_.clear();
  for (int y = border; y < h - border; ++y) {
    const float* a = eig_.ptr<float>(y - 1);
    const float* b = eig_.ptr<float>(y);
    const float* c = eig_.ptr<float>(y + 1);
    for (int x = border; x < w - border; ++x) {
      const float v = b[x];
      if (v < thr) continue;
      // strict on one side, non-strict on the other, so plateaus keep exactly one point
      if (v >= a[x - 1] && v >= a[x] && v >= a[x + 1] && v >= b[x - 1] && v > b[x + 1] &&
          v > c[x - 1] && v > c[x] && v > c[x + 1])
        candidates_.push_back({v, y * w + x});
    }
  }
  std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& l, const Candidate& r) {
    return l.value != r.value ? l.value > r.value : l.index < r.index;
  });

  const int limit = max_new < 0 ? p_.max_corners : std::min(max_new, p_.max_corners);
  const float md = static_cast<float>(p_.min_distance_px);
  if (md < 1.f) {
    for (const Candidate& c : candidates_) {
      if (static_cast<int>(out.corners.size()) >= limit) break;
      out.corners.emplace_back(static_cast<float>(c.index % w), static_cast<float>(c.index / w));
      out.strength.push_back(c.value);
    }
    return;
  }
  // greedy spacing with a grid of cells of side md: a cell holds at most 4 points md apart
  constexpr int kCellCap = 4;
  const int gw = static_cast<int>(std::ceil(static_cast<float>(w) / md));
  const int gh = static_cast<int>(std::ceil(static_cast<float>(h) / md));
  grid_count_.assign(static_cast<size_t>(gw) * gh, 0);
  grid_points_.resize(static_cast<size_t>(gw) * gh * kCellCap);
  const float md2 = md * md;
  auto is_free = [&](cv::Point2f p) {
    const int cx = static_cast<int>(p.x / md), cy = static_cast<int>(p.y / md);
    for (int yy = std::max(cy - 1, 0); yy <= std::min(cy + 1, gh - 1); ++yy)
      for (int xx = std::max(cx - 1, 0); xx <= std::min(cx + 1, gw - 1); ++xx) {
        const int cell = yy * gw + xx;
        for (int i = 0; i < grid_count_[cell]; ++i) {
          const cv::Point2f d = grid_points_[cell * kCellCap + i] - p;
          if (d.x * d.x + d.y * d.y < md2) return false;
        }
      }
    return true;
  };
  auto insert = [&](cv::Point2f p) {
    const int cx = std::clamp(static_cast<int>(p.x / md), 0, gw - 1);
    const int cy = std::clamp(static_cast<int>(p.y / md), 0, gh - 1);
    const int cell = cy * gw + cx;
    if (grid_count_[cell] < kCellCap) grid_points_[cell * kCellCap + grid_count_[cell]++] = p;
  };
  for (const cv::Point2f& p : keep_away)
    if (p.x >= 0.f && p.y >= 0.f && p.x < static_cast<float>(w) && p.y < static_cast<float>(h))
      insert(p);
  for (const Candidate& c : candidates_) {
    if (static_cast<int>(out.corners.size()) >= limit) break;
    const cv::Point2f p(static_cast<float>(c.index % w), static_cast<float>(c.index / w));
    if (!is_free(p)) continue;
    insert(p);
    out.corners.push_back(p);
    out.strength.push_back(c.value);
  }
}

}  // namespace roverloop::nav
