#include "nav/corner_detector.h"

#include <emmintrin.h>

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

namespace {
constexpr int kCellCap = 4;  // points md apart that one cell of side md can hold

// The cells of side md (the corners' spacing) that cover a w x h image.
cv::Size spacing_cells(int w, int h, float md) {
  return {static_cast<int>(std::ceil(static_cast<float>(w) / md)),
          static_cast<int>(std::ceil(static_cast<float>(h) / md))};
}
}  // namespace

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
  const float md = static_cast<float>(p_.min_distance_px);
  if (md >= 1.f) {  // detect's spacing cells, reserved before any corner is found
    const size_t cells = static_cast<size_t>(spacing_cells(w, h, md).area());
    grid_count_.reserve(cells);
    grid_points_.reserve(cells * kCellCap);
  }
  gradient_products(gray);
  min_eigenvalues(w, h);
}

// Sobel 3x3 gradients, scaled so a step of 1 (grey/255) per pixel gives 1, as the products
// Ix^2, IxIy, Iy^2 (zero on the border rows and columns). Eight pixels at a time in 16-bit
// integers (|gx|, |gy| <= 1020), converted to float exactly, then the same float roundings as one
// pixel at a time.
void CornerDetector::gradient_products(const cv::Mat& gray) {
  const int w = gray.cols, h = gray.rows;
  constexpr float k = 1.f / (8.f * 255.f);
  const __m128 kv = _mm_set1_ps(k);
  const __m128i zero = _mm_setzero_si128();
  auto bytes = [&](const uchar* p) {
    return _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)), zero);
  };
  auto store = [&](float* xx, float* xy, float* yy, __m128i g16x, __m128i g16y, bool high) {
    // sign-extend four 16-bit lanes to 32 bits
    const __m128i ix =
        _mm_srai_epi32(high ? _mm_unpackhi_epi16(g16x, g16x) : _mm_unpacklo_epi16(g16x, g16x), 16);
    const __m128i iy =
        _mm_srai_epi32(high ? _mm_unpackhi_epi16(g16y, g16y) : _mm_unpacklo_epi16(g16y, g16y), 16);
    const __m128 fx = _mm_mul_ps(_mm_cvtepi32_ps(ix), kv), fy = _mm_mul_ps(_mm_cvtepi32_ps(iy), kv);
    _mm_storeu_ps(xx, _mm_mul_ps(fx, fx));
    _mm_storeu_ps(xy, _mm_mul_ps(fx, fy));
    _mm_storeu_ps(yy, _mm_mul_ps(fy, fy));
  };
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
    int x = 1;
    for (; x + 8 <= w - 1; x += 8) {  // reads x - 1 .. x + 8, all inside the row
      const __m128i a0 = bytes(a + x - 1), a1 = bytes(a + x), a2 = bytes(a + x + 1);
      const __m128i b0 = bytes(b + x - 1), b2 = bytes(b + x + 1);
      const __m128i c0 = bytes(c + x - 1), c1 = bytes(c + x), c2 = bytes(c + x + 1);
      const __m128i gx = _mm_add_epi16(
          _mm_add_epi16(_mm_sub_epi16(a2, a0), _mm_slli_epi16(_mm_sub_epi16(b2, b0), 1)),
          _mm_sub_epi16(c2, c0));
      const __m128i gy = _mm_add_epi16(
          _mm_add_epi16(_mm_sub_epi16(c0, a0), _mm_slli_epi16(_mm_sub_epi16(c1, a1), 1)),
          _mm_sub_epi16(c2, a2));
      store(xx + x, xy + x, yy + x, gx, gy, false);
      store(xx + x + 4, xy + x + 4, yy + x + 4, gx, gy, true);
    }
    for (; x < w - 1; ++x) {
      const int gx = (a[x + 1] - a[x - 1]) + 2 * (b[x + 1] - b[x - 1]) + (c[x + 1] - c[x - 1]);
      const int gy = (c[x - 1] - a[x - 1]) + 2 * (c[x] - a[x]) + (c[x + 1] - a[x + 1]);
      const float fx = static_cast<float>(gx) * k, fy = static_cast<float>(gy) * k;
      xx[x] = fx * fx;
      xy[x] = fx * fy;
      yy[x] = fy * fy;
    }
  }
}

// col += add element by element; with `row`, the new sums are also copied there and then
// `sub` is taken off (col = col + add, row = col, col = col - sub: a row's window moving down).
static void add_rows(float* col, const float* add, float* row, const float* sub, int w) {
  int x = 0;
  for (; x + 4 <= w; x += 4) {
    const __m128 c = _mm_add_ps(_mm_loadu_ps(col + x), _mm_loadu_ps(add + x));
    if (!row) {
      _mm_storeu_ps(col + x, c);
      continue;
    }
    _mm_storeu_ps(row + x, c);
    _mm_storeu_ps(col + x, _mm_sub_ps(c, _mm_loadu_ps(sub + x)));
  }
  for (; x < w; ++x) {
    col[x] += add[x];
    if (!row) continue;
    row[x] = col[x];
    col[x] -= sub[x];
  }
}

// Four rows of w values (row l at rows + l * w) into w groups of four (element x * 4 + l).
static void interleave(const float* rows, float* lanes, int w) {
  int x = 0;
  for (; x + 4 <= w; x += 4) {
    __m128 r0 = _mm_loadu_ps(rows + x), r1 = _mm_loadu_ps(rows + w + x);
    __m128 r2 = _mm_loadu_ps(rows + 2 * w + x), r3 = _mm_loadu_ps(rows + 3 * w + x);
    _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
    _mm_storeu_ps(lanes + 4 * x, r0);
    _mm_storeu_ps(lanes + 4 * x + 4, r1);
    _mm_storeu_ps(lanes + 4 * x + 8, r2);
    _mm_storeu_ps(lanes + 4 * x + 12, r3);
  }
  for (; x < w; ++x)
    for (int l = 0; l < 4; ++l) lanes[4 * x + l] = rows[l * w + x];
}

// The first `rows` of four lanes (element x * 4 + l) back into rows: row l to out[l].
static void deinterleave(const float* lanes, float* const* out, int rows, int w) {
  int x = 0;
  for (; x + 4 <= w; x += 4) {
    __m128 r[4] = {_mm_loadu_ps(lanes + 4 * x), _mm_loadu_ps(lanes + 4 * x + 4),
                   _mm_loadu_ps(lanes + 4 * x + 8), _mm_loadu_ps(lanes + 4 * x + 12)};
    _MM_TRANSPOSE4_PS(r[0], r[1], r[2], r[3]);
    for (int l = 0; l < rows; ++l) _mm_storeu_ps(out[l] + x, r[l]);
  }
  for (; x < w; ++x)
    for (int l = 0; l < rows; ++l) out[l][x] = lanes[4 * x + l];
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
  // the sums of four rows, row after row (the last block's unused rows keep the block before's)
  rows_xx_.assign(static_cast<size_t>(w) * kLanes, 0.f);
  rows_xy_.assign(static_cast<size_t>(w) * kLanes, 0.f);
  rows_yy_.assign(static_cast<size_t>(w) * kLanes, 0.f);
  for (int y = 0; y < 2 * r; ++y) {
    add_rows(col_xx_.data(), ixx_.ptr<float>(y), nullptr, nullptr, w);
    add_rows(col_xy_.data(), ixy_.ptr<float>(y), nullptr, nullptr, w);
    add_rows(col_yy_.data(), iyy_.ptr<float>(y), nullptr, nullptr, w);
  }
  for (int y = 0; y < h; ++y) std::fill(eig_.ptr<float>(y), eig_.ptr<float>(y) + w, 0.f);
  // the responses of four rows, interleaved; zero in the r columns at either side
  eig_lanes_.assign(static_cast<size_t>(w) * kLanes, 0.f);
  float* eig_lanes = eig_lanes_.data();
  const __m128 half = _mm_set1_ps(0.5f);
  for (int y0 = r; y0 < h - r; y0 += kLanes) {
    const int rows = std::min(kLanes, h - r - y0);
    for (int l = 0; l < rows; ++l) {
      const int y = y0 + l;
      const size_t at = static_cast<size_t>(l) * w;
      add_rows(col_xx_.data(), ixx_.ptr<float>(y + r), rows_xx_.data() + at, ixx_.ptr<float>(y - r),
               w);
      add_rows(col_xy_.data(), ixy_.ptr<float>(y + r), rows_xy_.data() + at, ixy_.ptr<float>(y - r),
               w);
      add_rows(col_yy_.data(), iyy_.ptr<float>(y + r), rows_yy_.data() + at, iyy_.ptr<float>(y - r),
               w);
    }
    interleave(rows_xx_.data(), lanes_xx_.data(), w);
    interleave(rows_xy_.data(), lanes_xy_.data(), w);
    interleave(rows_yy_.data(), lanes_yy_.data(), w);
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
    for (int x = r; x < w - r; ++x) {
      sxx = _mm_add_ps(sxx, _mm_loadu_ps(cxx + (x + r) * kLanes));
      sxy = _mm_add_ps(sxy, _mm_loadu_ps(cxy + (x + r) * kLanes));
      syy = _mm_add_ps(syy, _mm_loadu_ps(cyy + (x + r) * kLanes));
      // smaller root of det(M - lambda I) = 0
      const __m128 half_tr = _mm_mul_ps(half, _mm_add_ps(sxx, syy));
      const __m128 half_diff = _mm_mul_ps(half, _mm_sub_ps(sxx, syy));
      const __m128 root =
          _mm_sqrt_ps(_mm_add_ps(_mm_mul_ps(half_diff, half_diff), _mm_mul_ps(sxy, sxy)));
      _mm_storeu_ps(eig_lanes + x * kLanes, _mm_sub_ps(half_tr, root));
      sxx = _mm_sub_ps(sxx, _mm_loadu_ps(cxx + (x - r) * kLanes));
      sxy = _mm_sub_ps(sxy, _mm_loadu_ps(cxy + (x - r) * kLanes));
      syy = _mm_sub_ps(syy, _mm_loadu_ps(cyy + (x - r) * kLanes));
    }
    float* e[kLanes];
    for (int l = 0; l < kLanes; ++l) e[l] = eig_.ptr<float>(y0 + std::min(l, rows - 1));
    deinterleave(eig_lanes, e, rows, w);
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

  // the maximum of finite values does not depend on their order; ties keep the running one
  __m128 max4 = _mm_setzero_ps();
  float max_v = 0.f;
  for (int y = border; y < h - border; ++y) {
    const float* e = eig_.ptr<float>(y);
    int x = border;
    for (; x + 4 <= w - border; x += 4) max4 = _mm_max_ps(_mm_loadu_ps(e + x), max4);
    for (; x < w - border; ++x) max_v = std::max(max_v, e[x]);
  }
  alignas(16) float lanes[4];
  _mm_store_ps(lanes, max4);
  for (const float v : lanes) max_v = std::max(max_v, v);
  const float thr = std::max(static_cast<float>(p_.noise_threshold),
                             static_cast<float>(p_.quality_level) * max_v);
  out.max_response = max_v;
  out.threshold = thr;
  if (max_v <= 0.f || max_v < static_cast<float>(p_.noise_threshold)) return;

  // local maxima over 3x3 that pass the threshold
  candidates_.clear();
  // strict on one side, non-strict on the other, so plateaus keep exactly one point
  auto is_peak = [](const float* a, const float* b, const float* c, int x, float v) {
    return v >= a[x - 1] && v >= a[x] && v >= a[x + 1] && v >= b[x - 1] && v > b[x + 1] &&
           v > c[x - 1] && v > c[x] && v > c[x + 1];
  };
  const __m128 thr4 = _mm_set1_ps(thr);
  for (int y = border; y < h - border; ++y) {
    const float* a = eig_.ptr<float>(y - 1);
    const float* b = eig_.ptr<float>(y);
    const float* c = eig_.ptr<float>(y + 1);
    int x = border;
    // four pixels at a time, the same comparisons as is_peak's
    for (; x + 4 <= w - border; x += 4) {
      const __m128 v = _mm_loadu_ps(b + x);
      __m128 m = _mm_cmpge_ps(v, thr4);
      m = _mm_and_ps(m, _mm_cmpge_ps(v, _mm_loadu_ps(a + x - 1)));
      m = _mm_and_ps(m, _mm_cmpge_ps(v, _mm_loadu_ps(a + x)));
      m = _mm_and_ps(m, _mm_cmpge_ps(v, _mm_loadu_ps(a + x + 1)));
      m = _mm_and_ps(m, _mm_cmpge_ps(v, _mm_loadu_ps(b + x - 1)));
      m = _mm_and_ps(m, _mm_cmpgt_ps(v, _mm_loadu_ps(b + x + 1)));
      m = _mm_and_ps(m, _mm_cmpgt_ps(v, _mm_loadu_ps(c + x - 1)));
      m = _mm_and_ps(m, _mm_cmpgt_ps(v, _mm_loadu_ps(c + x)));
      m = _mm_and_ps(m, _mm_cmpgt_ps(v, _mm_loadu_ps(c + x + 1)));
      for (int peaks = _mm_movemask_ps(m); peaks; peaks &= peaks - 1) {
        const int i = x + __builtin_ctz(peaks);
        candidates_.push_back({b[i], y * w + i});
      }
    }
    for (; x < w - border; ++x)
      if (b[x] >= thr && is_peak(a, b, c, x, b[x])) candidates_.push_back({b[x], y * w + x});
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
  // greedy spacing with a grid of cells of side md: a cell holds at most kCellCap points md apart
  const cv::Size cells = spacing_cells(w, h, md);
  const int gw = cells.width, gh = cells.height;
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
