#include "nav/foe.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace roverloop::nav {

const char* to_string(FoeStatus s) {
  switch (s) {
    case FoeStatus::kOk:
      return "ok";
    case FoeStatus::kTooFewVectors:
      return "too_few_vectors";
    case FoeStatus::kNoMotion:
      return "no_motion";
    case FoeStatus::kNearParallel:
      return "near_parallel";
  }
  return "?";
}

FoeEstimator::FoeEstimator(const FoeParams& params) : p_(params) {}

void FoeEstimator::reserve(size_t n) {
  rows_.reserve(n);
  use_.reserve(n);
  dist_.reserve(n);
  median_.reserve(n);
}

// least squares on the rows in use: the 2x2 normal equations solved by SVD (fixed size, so
// no allocation); the singular values give the conditioning
bool FoeEstimator::solve(cv::Point2f& foe, double& conditioning) const {
  Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
  Eigen::Vector2d atc = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < rows_.size(); ++i) {
    if (!use_[i]) continue;
    const Row& r = rows_[i];
    ata(0, 0) += r.a * r.a;
    ata(0, 1) += r.a * r.b;
    ata(1, 1) += r.b * r.b;
    atc(0) += r.a * r.c;
    atc(1) += r.b * r.c;
  }
  ata(1, 0) = ata(0, 1);
  Eigen::JacobiSVD<Eigen::Matrix2d> svd(ata, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector2d s = svd.singularValues();
  conditioning = s(0) > 0 ? s(1) / s(0) : 0.0;
  if (conditioning < p_.min_conditioning) return false;
  const Eigen::Vector2d x = svd.solve(atc);
  foe = cv::Point2f(static_cast<float>(x(0)), static_cast<float>(x(1)));
  return std::isfinite(x(0)) && std::isfinite(x(1));
}

void FoeEstimator::estimate(const std::vector<FlowVector>& flow, FoeResult& out) {
  out = FoeResult{};
  out.vectors_in = static_cast<int>(flow.size());
  rows_.clear();
  for (const FlowVector& f : flow) {
    const double u = f.to.x - f.from.x, v = f.to.y - f.from.y;
    const double n = std::hypot(u, v);
    if (!(n >= p_.min_flow_px)) continue;
    rows_.push_back({-v / n, u / n, (u * f.from.y - v * f.from.x) / n});
  }
  if (out.vectors_in < p_.min_vectors) {
    out.status = FoeStatus::kTooFewVectors;
    return;
  }
  if (static_cast<int>(rows_.size()) < p_.min_vectors) {
    out.status = FoeStatus::kNoMotion;
    return;
  }
  use_.assign(rows_.size(), 1);
  dist_.resize(rows_.size());
  cv::Point2f foe;
  double cond = 0.0;
  for (int it = 0;; ++it) {
    if (!solve(foe, cond)) {
      out.status = FoeStatus::kNearParallel;
      out.conditioning = cond;
      return;
    }
    // distances of the FOE from every line; trim those far beyond the median
    for (size_t i = 0; i < rows_.size(); ++i)
      dist_[i] = std::fabs(rows_[i].a * foe.x + rows_[i].b * foe.y - rows_[i].c);
    if (it >= p_.trim_iterations) break;
    median_.clear();
    for (size_t i = 0; i < rows_.size(); ++i)
      if (use_[i]) median_.push_back(dist_[i]);
    std::nth_element(median_.begin(), median_.begin() + median_.size() / 2, median_.end());
    const double limit = std::max(p_.trim_factor * median_[median_.size() / 2], p_.trim_min_px);
    int kept = 0;
    bool changed = false;
    for (size_t i = 0; i < rows_.size(); ++i) {
      const bool keep = dist_[i] <= limit;
      kept += keep;
      changed |= keep != static_cast<bool>(use_[i]);
    }
    if (!changed || kept < p_.min_vectors) break;  // converged, or trimming would leave too few
    for (size_t i = 0; i < rows_.size(); ++i) use_[i] = dist_[i] <= limit;
  }
  double ss = 0.0, div = 0.0;
  int used = 0;
  for (size_t i = 0; i < rows_.size(); ++i) {
    if (!use_[i]) continue;
    ss += dist_[i] * dist_[i];
    ++used;
  }
  for (const FlowVector& f : flow) div += (f.from - foe).dot(f.to - f.from);
  out.foe = foe;
  out.ok = true;
  out.status = FoeStatus::kOk;
  out.residual_px = std::sqrt(ss / std::max(used, 1));
  out.vectors_used = used;
  out.expanding = div >= 0.0;
  out.conditioning = cond;
}

}  // namespace roverloop::nav
