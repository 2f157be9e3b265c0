#include "nav/ground.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace roverloop::nav {

double yaw_rate(const CameraParams& cam, const cv::Vec3d& gyro_radps) {
  const double tilt = cam.tilt_deg * M_PI / 180.0;
  return -gyro_radps[1] * std::cos(tilt) - gyro_radps[2] * std::sin(tilt);
}

double camera_speed(const CameraParams& cam, double forward_mps, const cv::Vec3d* gyro_radps) {
  if (!gyro_radps) return std::abs(forward_mps);
  return std::hypot(forward_mps, yaw_rate(cam, *gyro_radps) * cam.lever_m);
}

GroundModel::GroundModel(const GroundParams& p, const CameraParams& cam)
    : p_(p),
      cam_(cam),
      prior_normal_(0, std::cos(cam.tilt_deg * M_PI / 180.0),
                    std::sin(cam.tilt_deg * M_PI / 180.0)) {}

void GroundModel::reserve(size_t n) {
  rays_.reserve(n);
  inv_ttc_.reserve(n);
  residual_.reserve(n);
  abs_residual_.reserve(n);
  weight_.reserve(n);
  cell_.reserve(2 * n);
  if (p_.fit_cell_px > 0) {  // the cells over the image the intrinsics imply
    const auto cells = [&](double centre) {
      return static_cast<size_t>(2 * (centre + 1) / p_.fit_cell_px) + 2;
    };
    cell_count_.reserve(cells(cam_.cx_px) * cells(cam_.cy_px));
  }
}

// The normalised ray of a pixel: (x_n, y_n, 1).
static Eigen::Vector3d ray(const CameraParams& cam, cv::Point2f px) {
  return {(px.x - cam.cx_px) / cam.fx_px, (px.y - cam.cy_px) / cam.fy_px, 1.0};
}

void GroundModel::place(const std::vector<FlowVector>& flow, const std::vector<FeatureTtc>& ttc,
                        const FoeResult& foe, double speed_mps, std::vector<FeaturePlace>& out,
                        GroundFit& fit) {
  out.assign(flow.size(), FeaturePlace{});
  fit = GroundFit{};
  fit.normal = prior_normal_;
  if (!foe.ok || !foe.expanding) return;
  // the prior: the speed along the optical axis is the camera's speed over |t|, t the direction
  // of travel (e_x, e_y, 1) that the FOE gives
  const double ex = (foe.foe.x - cam_.cx_px) / cam_.fx_px,
               ey = (foe.foe.y - cam_.cy_px) / cam_.fy_px;
  const double tz_prior = speed_mps / std::sqrt(1.0 + ex * ex + ey * ey);
  const Eigen::Vector3d g_prior = (tz_prior / cam_.height_m) * prior_normal_;
  fit.tz_mps = tz_prior;

  // the ground features: a TTC, and a ray below the prior ground's horizon
  rays_.clear();
  inv_ttc_.clear();
  cell_.clear();
  int cols = 1, rows = 1;  // of the cells that cover the fitted features
  const double side = p_.fit_cell_px;
  for (size_t i = 0; i < flow.size() && i < ttc.size(); ++i) {
    if (!ttc[i].ok || !(ttc[i].seconds > 0)) continue;
    const Eigen::Vector3d r = ray(cam_, flow[i].to);
    if (prior_normal_.dot(r) < p_.min_ray_drop) continue;
    rays_.push_back(r);
    inv_ttc_.push_back(1.0 / ttc[i].seconds);
    if (side > 0) {
      const int cx = static_cast<int>(std::max(0.f, flow[i].to.x) / side);
      const int cy = static_cast<int>(std::max(0.f, flow[i].to.y) / side);
      cols = std::max(cols, cx + 1);
      rows = std::max(rows, cy + 1);
      cell_.push_back(cx);
      cell_.push_back(cy);
    }
  }
  const size_t n = rays_.size();
  weight_.assign(n, 1.0);
  if (side > 0) {
    cell_count_.assign(static_cast<size_t>(cols) * rows, 0);
    for (size_t i = 0; i < n; ++i) ++cell_count_[cell_[2 * i + 1] * cols + cell_[2 * i]];
    for (size_t i = 0; i < n; ++i)
      weight_[i] = 1.0 / cell_count_[cell_[2 * i + 1] * cols + cell_[2 * i]];
  }
  Eigen::Vector3d g = g_prior;
  if (static_cast<int>(n) >= p_.min_fit_features && tz_prior > 0) {
    // IRLS with Tukey's biweight, held towards the prior
    residual_.resize(n);
    abs_residual_.resize(n);
    for (int it = 0; it < p_.fit_iterations; ++it) {
      for (size_t i = 0; i < n; ++i) {
        residual_[i] = inv_ttc_[i] - g.dot(rays_[i]);
        abs_residual_[i] = std::abs(residual_[i]);
      }
      std::nth_element(abs_residual_.begin(), abs_residual_.begin() + n / 2, abs_residual_.end());
      const double scale = std::max(1.4826 * abs_residual_[n / 2], 1e-3 * g_prior.norm());
      const double c = p_.tukey_c * scale;
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      Eigen::Vector3d b = Eigen::Vector3d::Zero();
      int used = 0;
      double used_weight = 0;  // the features' weights summed (used, when each weighs 1)
      for (size_t i = 0; i < n; ++i) {
        const double u = residual_[i] / c;
        if (std::abs(u) >= 1) continue;
        const double w = (1 - u * u) * (1 - u * u) * weight_[i];
        A += w * rays_[i] * rays_[i].transpose();
        b += w * inv_ttc_[i] * rays_[i];
        ++used;
        used_weight += weight_[i];
      }
      // the prior, worth prior_weight features in the data's own metric (A): along the
      // directions the features pin down it pulls little, as it should; without any, a little
      const Eigen::Matrix3d L = (p_.prior_weight / std::max(used_weight, 1.0)) * A +
                                1e-6 * std::max(A.trace(), 1e-9) * Eigen::Matrix3d::Identity();
      A += L;
      b += L * g_prior;
      g = A.ldlt().solve(b);
      fit.features = used;
    }
    const double cos_change = g.normalized().dot(prior_normal_);
    const bool sane = g.norm() > 0 && std::isfinite(g.norm()) &&
                      cos_change >= std::cos(p_.max_tilt_change_deg * M_PI / 180.0) &&
                      fit.features >= p_.min_fit_features;
    if (sane) {
      fit.fitted = true;
      fit.normal = g.normalized();
      fit.tz_mps = cam_.height_m * g.norm();
    }
  }

  // each feature's place
  for (size_t i = 0; i < flow.size() && i < ttc.size(); ++i) {
    if (!ttc[i].ok) continue;
    const Eigen::Vector3d P = ttc[i].seconds * fit.tz_mps * ray(cam_, flow[i].to);
    const double drop = fit.normal.dot(P);
    FeaturePlace& f = out[i];
    f.lateral_m = static_cast<float>(P.x());
    f.height_m = static_cast<float>(cam_.height_m - drop);
    f.obstacle = std::abs(P.x()) < p_.corridor_half_width_m && f.height_m > p_.min_height_m &&
                 drop > p_.below_camera_m;
  }
}

}  // namespace roverloop::nav
