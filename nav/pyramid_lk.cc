#include "nav/pyramid_lk.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace roverloop::nav {

namespace {

// The bilinear weights of a sub-pixel point over its 2x2 neighbourhood, whose top-left pixel is
// (x, y): a sample is w00 * I(y, x) + w01 * I(y, x+1) + w10 * I(y+1, x) + w11 * I(y+1, x+1).
struct Bilinear {
  int x, y;
  float w00, w01, w10, w11;
  explicit Bilinear(cv::Point2f p)
      : x(static_cast<int>(std::floor(p.x))), y(static_cast<int>(std::floor(p.y))) {
    const float ax = p.x - static_cast<float>(x), ay = p.y - static_cast<float>(y);
    w00 = (1 - ax) * (1 - ay);
    w01 = ax * (1 - ay);
    w10 = (1 - ax) * ay;
    w11 = ax * ay;
  }
};

}  // namespace

void check(const LkParams& p, const std::string& prefix) {
  config::check_ranges(p, prefix);
  check_rules(p, prefix);
}

void check_rules(const LkParams& p, const std::string& prefix) {
  if (p.window_px % 2 == 0)
    throw std::invalid_argument(prefix + ".window_px = " + std::to_string(p.window_px) +
                                " must be odd");
}

const char* to_string(TrackStatus s) {
  switch (s) {
    case TrackStatus::kOk:
      return "ok";
    case TrackStatus::kOutOfImage:
      return "out_of_image";
    case TrackStatus::kNoTexture:
      return "no_texture";
    case TrackStatus::kHighError:
      return "high_error";
  }
  return "?";
}

// the border of a padded image, mirrored from its inside (OpenCV's BORDER_REFLECT_101); the
// same in either orientation of the image
static void fill_border(cv::Mat& m, int pad) {
  const int w = m.cols - 2 * pad, h = m.rows - 2 * pad;
  // reflect-101 repeats with period 2n - 2; an image one pixel wide has only that pixel (the
  // period is 0 there, and mirroring step by step would never leave the range)
  auto refl = [](int i, int n) {
    if (n == 1) return 0;
    const int period = 2 * n - 2;
    i %= period;
    if (i < 0) i += period;
    return i < n ? i : period - i;
  };
  // the columns each side mirrors, the same in every row
  CV_Assert(pad <= Pyramid::kPad);
  int left[Pyramid::kPad], right[Pyramid::kPad];
  for (int x = 0; x < pad; ++x) {
    left[x] = pad + refl(x - pad, w);
    right[x] = pad + refl(w + x, w);
  }
  for (int y = pad; y < pad + h; ++y) {
    float* r = m.ptr<float>(y);
    for (int x = 0; x < pad; ++x) {
      r[x] = r[left[x]];
      r[pad + w + x] = r[right[x]];
    }
  }
  for (int y = 0; y < pad; ++y) {
    std::copy_n(m.ptr<float>(pad + refl(y - pad, h)), m.cols, m.ptr<float>(y));
    std::copy_n(m.ptr<float>(pad + refl(h + y, h)), m.cols, m.ptr<float>(pad + h + y));
  }
}

// A transposed padded image of `rows` x `cols` in `store`, which has one more row, zero: the
// tracker's column reads may run a few elements past the last row's end.
static cv::Mat& padded(cv::Mat& store, cv::Mat& view, int rows, int cols) {
  store.create(rows + 1, cols, CV_32F);
  std::fill_n(store.ptr<float>(rows), cols, 0.f);
  view = store.rowRange(0, rows);
  return view;
}

// 5-tap binomial blur and decimation by 2 from the inside of `src` into the inside of `dst`,
// both transposed (row = image column): along the image rows first, then along its columns,
// each output the same sum as in the upright image
static void pyr_down(const cv::Mat& src, cv::Mat& store, cv::Mat& dst, cv::Mat& tmp, int pad) {
  const int w = src.rows - 2 * pad, h = src.cols - 2 * pad;  // the image's width and height
  const int dw = (w + 1) / 2, dh = (h + 1) / 2;
  padded(store, dst, dw + 2 * pad, dh + 2 * pad);
  tmp.create(dw, src.cols, CV_32F);
  // the padding of src already mirrors the image, so the taps may reach into it
  for (int x = 0; x < dw; ++x) {
    const int c = 2 * x + pad;
    const float* s0 = src.ptr<float>(c - 2);
    const float* s1 = src.ptr<float>(c - 1);
    const float* s2 = src.ptr<float>(c);
    const float* s3 = src.ptr<float>(c + 1);
    const float* s4 = src.ptr<float>(c + 2);
    float* t = tmp.ptr<float>(x);
    for (int y = 0; y < src.cols; ++y)
      t[y] = (s0[y] + 4.f * s1[y] + 6.f * s2[y] + 4.f * s3[y] + s4[y]) * (1.f / 16.f);
  }
  for (int x = 0; x < dw; ++x) {
    const float* t = tmp.ptr<float>(x) + pad;
    float* d = dst.ptr<float>(x + pad) + pad;
    for (int y = 0; y < dh; ++y) {
      const int c = 2 * y;
      d[y] = (t[c - 2] + 4.f * t[c - 1] + 6.f * t[c] + 4.f * t[c + 1] + t[c + 2]) * (1.f / 16.f);
    }
  }
  fill_border(dst, pad);
}

// Scharr gradients in grey levels per pixel over the whole padded, transposed image (element
// [x][y] is pixel (x, y)); zero on its edge
static void scharr(const cv::Mat& img, cv::Mat& gx_store, cv::Mat& gx, cv::Mat& gy_store,
                   cv::Mat& gy) {
  const int w = img.rows, h = img.cols;
  padded(gx_store, gx, w, h);
  padded(gy_store, gy, w, h);
  // (cv::Mat::setTo allocates a temporary: clear the edge by hand)
  std::fill_n(gx.ptr<float>(0), h, 0.f);
  std::fill_n(gy.ptr<float>(0), h, 0.f);
  std::fill_n(gx.ptr<float>(w - 1), h, 0.f);
  std::fill_n(gy.ptr<float>(w - 1), h, 0.f);
  for (int x = 1; x < w - 1; ++x) {
    const float* a = img.ptr<float>(x - 1);
    const float* b = img.ptr<float>(x);
    const float* c = img.ptr<float>(x + 1);
    float* dx = gx.ptr<float>(x);
    float* dy = gy.ptr<float>(x);
    dx[0] = dy[0] = dx[h - 1] = dy[h - 1] = 0.f;
    for (int y = 1; y < h - 1; ++y) {
      dx[y] = (3.f * (c[y - 1] - a[y - 1]) + 10.f * (c[y] - a[y]) + 3.f * (c[y + 1] - a[y + 1])) *
              (1.f / 32.f);
      dy[y] = (3.f * (a[y + 1] - a[y - 1]) + 10.f * (b[y + 1] - b[y - 1]) +
               3.f * (c[y + 1] - c[y - 1])) *
              (1.f / 32.f);
    }
  }
}

void Pyramid::build(const cv::Mat& gray8, int max_level) {
  CV_Assert(gray8.type() == CV_8UC1);
  int levels = 1;
  for (int s = std::min(gray8.cols, gray8.rows) / 2; levels <= max_level && s >= 16; s /= 2)
    ++levels;
  for (std::vector<cv::Mat>* v : {&img_, &gx_, &gy_, &img_store_, &gx_store_, &gy_store_, &tmp_})
    v->resize(levels);
  size_.resize(levels);
  const int pad = kPad;
  cv::transpose(gray8, gray_t_);
  padded(img_store_[0], img_[0], gray8.cols + 2 * pad, gray8.rows + 2 * pad);
  cv::Mat inside = img_[0](cv::Rect(pad, pad, gray8.rows, gray8.cols));
  gray_t_.convertTo(inside, CV_32F);
  fill_border(img_[0], pad);
  size_[0] = gray8.size();
  for (int l = 1; l < levels; ++l) {
    pyr_down(img_[l - 1], img_store_[l], img_[l], tmp_[l], pad);
    size_[l] = cv::Size(img_[l].rows - 2 * pad, img_[l].cols - 2 * pad);
  }
  for (int l = 0; l < levels; ++l) scharr(img_[l], gx_store_[l], gx_[l], gy_store_[l], gy_[l]);
}

namespace {

using Lanes = PyramidLk::Lanes;
using LaneBits = int32_t __attribute__((vector_size(16)));
constexpr int kLanes = 4;
constexpr int kMaxBlocks = (41 + kLanes - 1) / kLanes;  // the largest window, 41 px

Lanes load(const float* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

Lanes lane_abs(Lanes v) {
  return reinterpret_cast<Lanes>(reinterpret_cast<LaneBits>(v) & 0x7fffffff);
}

// the bilinear samples at rows y .. y + 3 of the column pair c0 (x) and c1 (x + 1) of a
// transposed image: w00 I(y, x) + w01 I(y, x + 1) + w10 I(y + 1, x) + w11 I(y + 1, x + 1)
Lanes sample(const Bilinear& b, const float* c0, const float* c1, int y) {
  return b.w00 * load(c0 + y) + b.w01 * load(c1 + y) + b.w10 * load(c0 + y + 1) +
         b.w11 * load(c1 + y + 1);
}

// the lanes' sums of the window's `side` rows, added in row order
double total(const Lanes* s, int side) {
  float lanes[kMaxBlocks * kLanes];
  std::memcpy(lanes, s, sizeof(Lanes) * ((side + kLanes - 1) / kLanes));
  double sum = 0;
  for (int j = 0; j < side; ++j) sum += lanes[j];
  return sum;
}

// f(std::integral_constant<int, v>) for the run-time value v in 1 .. N
template <int N, class F>
void with_constant(int v, F&& f) {
  if constexpr (N > 1) {
    if (v < N) return with_constant<N - 1>(v, f);
  }
  f(std::integral_constant<int, N>{});
}

}  // namespace

// The window's buffers at their size now (the window's side fixes it), so that no call allocates.
PyramidLk::PyramidLk(const LkParams& params) : p_(params) {
  const int side = 2 * (p_.window_px / 2) + 1;
  const size_t size = static_cast<size_t>(side) * ((side + kLanes - 1) / kLanes);
  t_.resize(size);
  tx_.resize(size);
  ty_.resize(size);
}

void PyramidLk::track(const Pyramid& prev, const Pyramid& cur, const std::vector<cv::Point2f>& from,
                      std::vector<cv::Point2f>& to, std::vector<TrackStatus>& status,
                      std::vector<float>& error, bool use_guess) {
  CV_Assert(prev.levels() == cur.levels() && !prev.empty());
  CV_Assert(prev.size(0) == cur.size(0));
  const int pad = Pyramid::kPad;
  const size_t n = from.size();
  if (!use_guess || to.size() != n) to.assign(from.begin(), from.end());
  status.assign(n, TrackStatus::kOk);
  error.assign(n, 0.f);
  const int r = p_.window_px / 2;
  const int side = 2 * r + 1;
  const int area = side * side;
  // The window is held by column, four rows to a block of lanes: a window row's sums run in a
  // lane of their own over the columns, in the order a row-by-row loop adds them, so that four
  // rows are summed at once with the same roundings; the rows' sums are then added in row order
  // (total). Lanes past the last row hold samples below the window and are never added.
  const int block_count = (side + kLanes - 1) / kLanes;
  t_.resize(side * block_count);
  tx_.resize(side * block_count);
  ty_.resize(side * block_count);
  Lanes* const t = t_.data();
  Lanes* const tx = tx_.data();
  Lanes* const ty = ty_.data();
  const int top = prev.levels() - 1;
  const float eps2 = static_cast<float>(p_.epsilon_px * p_.epsilon_px);

  // the loops over a column's blocks unrolled, their sums held in registers
  with_constant<kMaxBlocks>(block_count, [&](auto constant) {
    constexpr int blocks = decltype(constant)::value;
    for (size_t k = 0; k < n; ++k) {
      // guess g (motion at the current level) starts as the initial guess scaled to the top
      const float top_scale = 1.f / static_cast<float>(1 << top);
      cv::Point2f g = (to[k] - from[k]) * top_scale;
      TrackStatus st = TrackStatus::kOk;
      float err = 0.f;
      for (int level = top; level >= 0; --level) {
        const float scale = 1.f / static_cast<float>(1 << level);
        const cv::Mat& I = prev.image(level);
        const cv::Mat& Ix = prev.grad_x(level);
        const cv::Mat& Iy = prev.grad_y(level);
        const cv::Mat& J = cur.image(level);
        // positions in the padded images: the image starts at (pad, pad); the images are
        // transposed, a row per image column
        const int w = I.rows, h = I.cols;
        const cv::Point2f p = from[k] * scale + cv::Point2f(pad, pad);
        // the template window with bilinear weights that are the same for every sample
        const Bilinear a(p);
        const int px = a.x, py = a.y;
        const bool fits = px - r >= 1 && py - r >= 1 && px + r + 2 < w && py + r + 2 < h;
        if (!fits) {
          if (level == 0) st = TrackStatus::kOutOfImage;
          if (level > 0) g *= 2.f;
          continue;
        }
        Lanes sxx[blocks] = {}, sxy[blocks] = {}, syy[blocks] = {};
        for (int i = 0; i < side; ++i) {
          const int x = px - r + i;
          const float *i0 = I.ptr<float>(x), *i1 = I.ptr<float>(x + 1);
          const float *x0 = Ix.ptr<float>(x), *x1 = Ix.ptr<float>(x + 1);
          const float *y0 = Iy.ptr<float>(x), *y1 = Iy.ptr<float>(x + 1);
          for (int q = 0; q < blocks; ++q) {
            const int y = py - r + kLanes * q, e = i * blocks + q;
            t[e] = sample(a, i0, i1, y);
            tx[e] = sample(a, x0, x1, y);
            ty[e] = sample(a, y0, y1, y);
            sxx[q] += tx[e] * tx[e];
            sxy[q] += tx[e] * ty[e];
            syy[q] += ty[e] * ty[e];
          }
        }
        const double gxx = total(sxx, side), gxy = total(sxy, side), gyy = total(syy, side);
        const double det = gxx * gyy - gxy * gxy;
        const double min_eig =
            (0.5 * (gxx + gyy) - std::sqrt(0.25 * (gxx - gyy) * (gxx - gyy) + gxy * gxy)) / area;
        if (min_eig < p_.min_eigen || det <= 0) {
          if (level == 0) st = TrackStatus::kNoTexture;
          if (level > 0) g *= 2.f;
          continue;
        }
        const double inv_det = 1.0 / det;
        cv::Point2f d(0.f, 0.f);
        bool inside = true;
        for (int it = 0; it < p_.max_iterations; ++it) {
          const cv::Point2f q = p + g + d;
          const Bilinear b(q);
          const int qx = b.x, qy = b.y;
          if (qx - r < 0 || qy - r < 0 || qx + r + 1 >= w || qy + r + 1 >= h) {
            inside = false;
            break;
          }
          Lanes s1[blocks] = {}, s2[blocks] = {}, sa[blocks] = {};
          for (int i = 0; i < side; ++i) {
            const float *j0 = J.ptr<float>(qx - r + i), *j1 = J.ptr<float>(qx - r + i + 1);
            for (int c = 0; c < blocks; ++c) {
              const int e = i * blocks + c;
              const Lanes res = t[e] - sample(b, j0, j1, qy - r + kLanes * c);
              s1[c] += tx[e] * res;
              s2[c] += ty[e] * res;
              sa[c] += lane_abs(res);
            }
          }
          const double b1 = total(s1, side), b2 = total(s2, side);
          err = static_cast<float>(total(sa, side) / area);
          const cv::Point2f delta(static_cast<float>((gyy * b1 - gxy * b2) * inv_det),
                                  static_cast<float>((gxx * b2 - gxy * b1) * inv_det));
          d += delta;
          if (delta.x * delta.x + delta.y * delta.y < eps2) break;
        }
        if (!inside) {
          if (level == 0) st = TrackStatus::kOutOfImage;
          if (level > 0) g *= 2.f;
          continue;
        }
        g = level > 0 ? (g + d) * 2.f : g + d;
      }
      to[k] = from[k] + g;
      const cv::Size full = cur.size(0);
      if (st == TrackStatus::kOk &&
          (to[k].x < 0 || to[k].y < 0 || to[k].x > full.width - 1 || to[k].y > full.height - 1))
        st = TrackStatus::kOutOfImage;
      if (st == TrackStatus::kOk && err > static_cast<float>(p_.max_error))
        st = TrackStatus::kHighError;
      status[k] = st;
      error[k] = err;
    }
  });
}

}  // namespace roverloop::nav
