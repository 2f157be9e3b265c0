#include "sim/terrain.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "sim/random.h"

namespace roverloop::sim {

namespace {

// fBm by spectral synthesis: random phases, amplitude |f|^-(H+1) (power ~ f^-(2H+2)), inverse DFT
std::vector<float> fbm(int n, double hurst, std::mt19937_64& rng) {
  const int m = cv::getOptimalDFTSize(n);
  cv::Mat spec(m, m, CV_32FC2, cv::Scalar(0, 0));
  std::normal_distribution<float> g(0.f, 1.f);
  for (int v = 0; v < m; ++v)
    for (int u = 0; u < m; ++u) {
      const double fu = u <= m / 2 ? u : u - m, fv = v <= m / 2 ? v : v - m;
      const double f = std::hypot(fu, fv);
      const float a = f > 0 ? static_cast<float>(std::pow(f, -(hurst + 1.0))) : 0.f;
      spec.at<cv::Vec2f>(v, u) = cv::Vec2f(a * g(rng), a * g(rng));
    }
  cv::Mat field;
  cv::dft(spec, field, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  std::vector<float> h(static_cast<size_t>(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) h[static_cast<size_t>(j) * n + i] = field.at<float>(j, i);
  return h;
}

double rms_slope(const std::vector<float>& h, int n, int step, double spacing) {
  double ss = 0;
  long cnt = 0;
  for (int j = 0; j + step < n; j += std::max(1, step / 2))
    for (int i = 0; i + step < n; i += std::max(1, step / 2)) {
      const double dx =
          h[static_cast<size_t>(j) * n + i + step] - h[static_cast<size_t>(j) * n + i];
      const double dy =
          h[static_cast<size_t>(j + step) * n + i] - h[static_cast<size_t>(j) * n + i];
      ss += dx * dx + dy * dy;
      cnt += 2;
    }
  return cnt ? std::sqrt(ss / cnt) / (step * spacing) : 0.0;
}

}  // namespace

Terrain::Terrain(const TerrainParams& p, uint64_t seed) : p_(p) {
  n_ = static_cast<int>(std::lround(p.size_m / p.spacing_m)) + 1;
  std::mt19937_64 rng = make_rng(seed, "terrain");
  // relief scaled to the RMS slope at 1 m
  h_ = fbm(n_, p.hurst, rng);
  const int base = std::max(1, static_cast<int>(std::lround(1.0 / p.spacing_m)));
  const double s = rms_slope(h_, n_, base, p.spacing_m);
  const double want = std::tan(p.rms_slope_deg * M_PI / 180.0);
  const float scale = s > 0 ? static_cast<float>(want / s) : 0.f;
  for (float& v : h_) v *= scale;

  // craters: N(>D) = n1 D^-2 per m^2 between d_min and d_max, sizes by inverse CDF
  const CraterParams& c = p.craters;
  if (c.density_per_m2 > 0 && c.d_max_m > c.d_min_m) {
    const double area = p.size_m * p.size_m;
    const double a = std::pow(c.d_min_m, -2), b = std::pow(c.d_max_m, -2);
    std::poisson_distribution<int> count(area * c.density_per_m2 * (a - b));
    const int nc = count(rng);
    for (int k = 0; k < nc; ++k) {
      const double u = uniform01(rng);
      const double d = std::pow(a - u * (a - b), -0.5);
      const double x = (uniform01(rng) - 0.5) * p.size_m, y = (uniform01(rng) - 0.5) * p.size_m;
      craters_.push_back({x, y, d});
    }
    for (const Crater& cr : craters_) {
      const double r0 = 0.5 * cr.diameter_m, depth = c.depth_ratio * cr.diameter_m,
                   rim = c.rim_ratio * cr.diameter_m;
      const int reach = static_cast<int>(std::ceil(3 * r0 / p.spacing_m));
      const int ci = static_cast<int>(std::lround((cr.x_m + half_size()) / p.spacing_m));
      const int cj = static_cast<int>(std::lround((cr.y_m + half_size()) / p.spacing_m));
      for (int j = std::max(0, cj - reach); j <= std::min(n_ - 1, cj + reach); ++j)
        for (int i = std::max(0, ci - reach); i <= std::min(n_ - 1, ci + reach); ++i) {
          const double x = -half_size() + i * p.spacing_m, y = -half_size() + j * p.spacing_m;
          const double r = std::hypot(x - cr.x_m, y - cr.y_m) / r0;
          // a bowl inside the rim, the rim decaying as r^-3 outside
          const double dz = r < 1 ? depth * (r * r - 1) + rim : rim / (r * r * r);
          h_[static_cast<size_t>(j) * n_ + i] += static_cast<float>(dz);
        }
    }
  }
  // constant incline
  if (p.slope_deg != 0.0) {
    const double g = std::tan(p.slope_deg * M_PI / 180.0), az = p.slope_azimuth_deg * M_PI / 180.0;
    for (int j = 0; j < n_; ++j)
      for (int i = 0; i < n_; ++i) {
        const double x = -half_size() + i * p.spacing_m, y = -half_size() + j * p.spacing_m;
        h_[static_cast<size_t>(j) * n_ + i] +=
            static_cast<float>(g * (x * std::cos(az) + y * std::sin(az)));
      }
  }
  // the start (origin) at height 0
  const float h0 = static_cast<float>(height(0, 0));
  for (float& v : h_) v -= h0;
  const auto [lo, hi] = std::minmax_element(h_.begin(), h_.end());
  min_ = *lo;
  max_ = *hi;
}

double Terrain::height(double x, double y) const {
  const double fx = std::clamp((x + half_size()) / p_.spacing_m, 0.0, n_ - 1.000001);
  const double fy = std::clamp((y + half_size()) / p_.spacing_m, 0.0, n_ - 1.000001);
  const int i = static_cast<int>(fx), j = static_cast<int>(fy);
  const double u = fx - i, v = fy - j;
  // Bullet's split: the diagonal from (i, j) to (i+1, j+1)
  const double h00 = at(i, j), h11 = at(i + 1, j + 1);
  if (v >= u) return h00 + u * (h11 - at(i, j + 1)) + v * (at(i, j + 1) - h00);
  return h00 + u * (at(i + 1, j) - h00) + v * (h11 - at(i + 1, j));
}

Eigen::Vector3d Terrain::normal(double x, double y, double radius_m) const {
  const double e = radius_m > 0 ? radius_m : 0.5 * p_.spacing_m;
  const double dx = (height(x + e, y) - height(x - e, y)) / (2 * e);
  const double dy = (height(x, y + e) - height(x, y - e)) / (2 * e);
  return Eigen::Vector3d(-dx, -dy, 1).normalized();
}

double Terrain::rms_slope_deg(double baseline_m) const {
  const int step = std::max(1, static_cast<int>(std::lround(baseline_m / p_.spacing_m)));
  return std::atan(rms_slope(h_, n_, step, p_.spacing_m)) * 180.0 / M_PI;
}

Mesh Terrain::mesh(int stride) const {
  Mesh m;
  stride = std::max(1, stride);
  const int k = (n_ - 1) / stride + 1;
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      const int si = std::min(i * stride, n_ - 1), sj = std::min(j * stride, n_ - 1);
      m.vertices.emplace_back(static_cast<float>(-half_size() + si * p_.spacing_m),
                              static_cast<float>(-half_size() + sj * p_.spacing_m), at(si, sj));
    }
  for (int j = 0; j + 1 < k; ++j)
    for (int i = 0; i + 1 < k; ++i) {
      const uint32_t a = j * k + i, b = a + 1, c = a + k, d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});  // same diagonal as Bullet
    }
  m.compute_normals();
  return m;
}

}  // namespace roverloop::sim
