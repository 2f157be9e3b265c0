#include "nav/pyramid_lk.h"

#include <cmath>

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
  // the sample at column i of the rows r0 (y) and r1 (y + 1)
  float at(const float* r0, const float* r1, int i) const {
    return w00 * r0[i] + w01 * r0[i + 1] + w10 * r1[i] + w11 * r1[i + 1];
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

// the border of a padded image, mirrored from its inside (OpenCV's BORDER_REFLECT_101)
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
  for (int y = pad; y < pad + h; ++y) {
    float* r = m.ptr<float>(y);
    for (int x = 0; x < pad; ++x) {
      r[x] = r[pad + refl(x - pad, w)];
      r[pad + w + x] = r[pad + refl(w + x, w)];
    }
  }
  for (int y = 0; y < pad; ++y) {
    std::copy_n(m.ptr<float>(pad + refl(y - pad, h)), m.cols, m.ptr<float>(y));
    std::copy_n(m.ptr<float>(pad + refl(h + y, h)), m.cols, m.ptr<float>(pad + h + y));
  }
}

// 5-tap binomial blur and decimation by 2 from the inside of `src` into the inside of `dst`
static void pyr_down(const cv::Mat& src, cv::Mat& dst, cv::Mat& tmp, int pad) {
  const int w = src.cols - 2 * pad, h = src.rows - 2 * pad;
  const int dw = (w + 1) / 2, dh = (h + 1) / 2;
  dst.create(dh + 2 * pad, dw + 2 * pad, CV_32F);
  tmp.create(src.rows, dw, CV_32F);
  // the padding of src already mirrors the image, so the taps may reach into it
  for (int y = 0; y < src.rows; ++y) {
    const float* s = src.ptr<float>(y) + pad;
    float* t = tmp.ptr<float>(y);
    for (int x = 0; x < dw; ++x) {
      const int c = 2 * x;
      t[x] = (s[c - 2] + 4.f * s[c - 1] + 6.f * s[c] + 4.f * s[c + 1] + s[c + 2]) * (1.f / 16.f);
    }
  }
  for (int y = 0; y < dh; ++y) {
    const int c = 2 * y + pad;
    const float* r0 = tmp.ptr<float>(c - 2);
    const float* r1 = tmp.ptr<float>(c - 1);
    const float* r2 = tmp.ptr<float>(c);
    const float* r3 = tmp.ptr<float>(c + 1);
    const float* r4 = tmp.ptr<float>(c + 2);
    float* d = dst.ptr<float>(y + pad) + pad;
    for (int x = 0; x < dw; ++x)
      d[x] = (r0[x] + 4.f * r1[x] + 6.f * r2[x] + 4.f * r3[x] + r4[x]) * (1.f / 16.f);
  }
  fill_border(dst, pad);
}

// Scharr gradients in grey levels per pixel over the whole padded image; zero on its edge
static void scharr(const cv::Mat& img, cv::Mat& gx, cv::Mat& gy) {
  const int w = img.cols, h = img.rows;
  gx.create(h, w, CV_32F);
  gy.create(h, w, CV_32F);
  // (cv::Mat::setTo allocates a temporary: clear the edge by hand)
  std::fill_n(gx.ptr<float>(0), w, 0.f);
  std::fill_n(gy.ptr<float>(0), w, 0.f);
  std::fill_n(gx.ptr<float>(h - 1), w, 0.f);
  std::fill_n(gy.ptr<float>(h - 1), w, 0.f);
  for (int y = 1; y < h - 1; ++y) {
    const float* a = img.ptr<float>(y - 1);
    const float* b = img.ptr<float>(y);
    const float* c = img.ptr<float>(y + 1);
    float* dx = gx.ptr<float>(y);
    float* dy = gy.ptr<float>(y);
    dx[0] = dy[0] = dx[w - 1] = dy[w - 1] = 0.f;
    for (int x = 1; x < w - 1; ++x) {
      dx[x] = (3.f * (a[x + 1] - a[x - 1]) + 10.f * (b[x + 1] - b[x - 1]) +
               3.f * (c[x + 1] - c[x - 1])) *
              (1.f / 32.f);
      dy[x] = (3.f * (c[x - 1] - a[x - 1]) + 10.f * (c[x] - a[x]) + 3.f * (c[x + 1] - a[x + 1])) *
              (1.f / 32.f);
    }
  }
}

void Pyramid::build(const cv::Mat& gray8, int max_level) {
  CV_Assert(gray8.type() == CV_8UC1);
  int levels = 1;
  for (int s = std::min(gray8.cols, gray8.rows) / 2; levels <= max_level && s >= 16; s /= 2)
    ++levels;
  img_.resize(levels);
  gx_.resize(levels);
  gy_.resize(levels);
  size_.resize(levels);
  tmp_.resize(levels);
  const int pad = kPad;
  img_[0].create(gray8.rows + 2 * pad, gray8.cols + 2 * pad, CV_32F);
  cv::Mat inside = img_[0](cv::Rect(pad, pad, gray8.cols, gray8.rows));
  gray8.convertTo(inside, CV_32F);
  fill_border(img_[0], pad);
  size_[0] = gray8.size();
  for (int l = 1; l < levels; ++l) {
    pyr_down(img_[l - 1], img_[l], tmp_[l], pad);
    size_[l] = cv::Size(img_[l].cols - 2 * pad, img_[l].rows - 2 * pad);
  }
  for (int l = 0; l < levels; ++l) scharr(img_[l], gx_[l], gy_[l]);
}

PyramidLk::PyramidLk(const LkParams& params) : p_(params) {}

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
  t_.resize(area);
  tx_.resize(area);
  ty_.resize(area);
  const int top = prev.levels() - 1;
  const float eps2 = static_cast<float>(p_.epsilon_px * p_.epsilon_px);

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
      // positions in the padded images: the image starts at (pad, pad)
      const int w = I.cols, h = I.rows;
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
      double gxx = 0, gxy = 0, gyy = 0;
      for (int j = 0; j < side; ++j) {
        const int row = py - r + j, col = px - r;
        const float* i0 = I.ptr<float>(row) + col;
        const float* i1 = I.ptr<float>(row + 1) + col;
        const float* x0 = Ix.ptr<float>(row) + col;
        const float* x1 = Ix.ptr<float>(row + 1) + col;
        const float* y0 = Iy.ptr<float>(row) + col;
        const float* y1 = Iy.ptr<float>(row + 1) + col;
        float* t = &t_[j * side];
        float* tx = &tx_[j * side];
        float* ty = &ty_[j * side];
        float sxx = 0, sxy = 0, syy = 0;
        for (int i = 0; i < side; ++i) {
          t[i] = a.at(i0, i1, i);
          tx[i] = a.at(x0, x1, i);
          ty[i] = a.at(y0, y1, i);
          sxx += tx[i] * tx[i];
          sxy += tx[i] * ty[i];
          syy += ty[i] * ty[i];
        }
        gxx += sxx;
        gxy += sxy;
        gyy += syy;
      }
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
        double b1 = 0, b2 = 0, abs_sum = 0;
        for (int j = 0; j < side; ++j) {
          const float* j0 = J.ptr<float>(qy - r + j) + (qx - r);
          const float* j1 = J.ptr<float>(qy - r + j + 1) + (qx - r);
          const float* t = &t_[j * side];
          const float* tx = &tx_[j * side];
          const float* ty = &ty_[j * side];
          float s1 = 0, s2 = 0, sa = 0;
          for (int i = 0; i < side; ++i) {
            const float e = t[i] - b.at(j0, j1, i);
            s1 += tx[i] * e;
            s2 += ty[i] * e;
            sa += std::fabs(e);
          }
          b1 += s1;
          b2 += s2;
          abs_sum += sa;
        }
        err = static_cast<float>(abs_sum / area);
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
}

}  // namespace roverloop::nav
