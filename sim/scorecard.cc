#include "sim/scorecard.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace roverloop::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The q-quantile (0..1) of v by nearest rank; v is reordered. 0 for an empty v.
template <class T>
double quantile(std::vector<T>& v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return static_cast<double>(v[k]);
}

FlowStats::Band band_of(std::vector<float> e, int row0, int row1, double close_px,
                        double wrong_px) {
  FlowStats::Band b;
  b.row0 = row0;
  b.row1 = row1;
  b.vectors = e.size();
  if (e.empty()) return b;
  const double n = static_cast<double>(e.size());
  b.over_close = std::count_if(e.begin(), e.end(), [&](float x) { return x > close_px; }) / n;
  b.over_wrong = std::count_if(e.begin(), e.end(), [&](float x) { return x > wrong_px; }) / n;
  b.median_px = quantile(e, 0.5);
  b.p90_px = quantile(e, 0.9);
  return b;
}

}  // namespace

FlowStats::FlowStats(int height, int band_rows)
    : band_rows_(std::max(1, band_rows)),
      by_band_(static_cast<size_t>((std::max(1, height) + band_rows_ - 1) / band_rows_)) {}

void FlowStats::add(float y, float error_px) {
  const int b =
      std::clamp(static_cast<int>(y) / band_rows_, 0, static_cast<int>(by_band_.size()) - 1);
  by_band_[static_cast<size_t>(b)].push_back(error_px);
}

void FlowStats::merge(const FlowStats& o) {
  for (size_t b = 0; b < by_band_.size() && b < o.by_band_.size(); ++b)
    by_band_[b].insert(by_band_[b].end(), o.by_band_[b].begin(), o.by_band_[b].end());
}

FlowStats::Band FlowStats::overall(double close_px, double wrong_px) const {
  std::vector<float> all;
  for (const auto& b : by_band_) all.insert(all.end(), b.begin(), b.end());
  return band_of(std::move(all), 0, band_rows_ * static_cast<int>(by_band_.size()), close_px,
                 wrong_px);
}

std::vector<FlowStats::Band> FlowStats::bands(double close_px, double wrong_px) const {
  std::vector<Band> out;
  for (size_t b = 0; b < by_band_.size(); ++b) {
    const int row0 = static_cast<int>(b) * band_rows_;
    out.push_back(band_of(by_band_[b], row0, row0 + band_rows_, close_px, wrong_px));
  }
  return out;
}

std::optional<cv::Point2f> true_flow_at(const FlowTruth& t, cv::Point2f p) {
  const int w = t.flow.cols, h = t.flow.rows;
  auto valid = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < w && y < h && t.valid.at<uint8_t>(y, x) != 0;
  };
  const int x0 = static_cast<int>(std::floor(p.x)), y0 = static_cast<int>(std::floor(p.y));
  if (valid(x0, y0) && valid(x0 + 1, y0) && valid(x0, y0 + 1) && valid(x0 + 1, y0 + 1)) {
    const float ax = p.x - static_cast<float>(x0), ay = p.y - static_cast<float>(y0);
    auto f = [&](int x, int y) {
      const cv::Vec2f v = t.flow.at<cv::Vec2f>(y, x);
      return cv::Point2f(v[0], v[1]);
    };
    return (1 - ay) * ((1 - ax) * f(x0, y0) + ax * f(x0 + 1, y0)) +
           ay * ((1 - ax) * f(x0, y0 + 1) + ax * f(x0 + 1, y0 + 1));
  }
  const int xn = static_cast<int>(std::lround(p.x)), yn = static_cast<int>(std::lround(p.y));
  if (!valid(xn, yn)) return std::nullopt;
  const cv::Vec2f v = t.flow.at<cv::Vec2f>(yn, xn);
  return cv::Point2f(v[0], v[1]);
}

cv::Mat near_sky(const cv::Mat& instances, int r) {
  cv::Mat sky = instances == kSkyId, out;
  cv::dilate(sky, out, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1)));
  return out;
}

void flow_errors(const std::vector<cv::Point2f>& from, const std::vector<cv::Point2f>& to,
                 const FlowTruth& truth, double border_px, std::vector<float>& out,
                 const cv::Mat& apart) {
  out.assign(from.size(), std::numeric_limits<float>::quiet_NaN());
  const float b = static_cast<float>(border_px);
  const float xmax = static_cast<float>(truth.flow.cols - 1) - b;
  const float ymax = static_cast<float>(truth.flow.rows - 1) - b;
  for (size_t i = 0; i < from.size() && i < to.size(); ++i) {
    const std::optional<cv::Point2f> f = true_flow_at(truth, from[i]);
    if (!f) continue;
    const cv::Point2f end = from[i] + *f;
    if (end.x < b || end.y < b || end.x > xmax || end.y > ymax) continue;
    if (!apart.empty() &&
        apart.at<uint8_t>(
            std::clamp(static_cast<int>(std::lround(from[i].y)), 0, apart.rows - 1),
            std::clamp(static_cast<int>(std::lround(from[i].x)), 0, apart.cols - 1))) {
      out[i] = std::numeric_limits<float>::infinity();
      continue;
    }
    out[i] = static_cast<float>(cv::norm(to[i] - end));
  }
}

double foe_error_px(cv::Point2f e, const Eigen::Vector2d& t) {
  return std::hypot(static_cast<double>(e.x) - t.x(), static_cast<double>(e.y) - t.y());
}

double cluster_ttc_error(double estimate_s, const std::vector<cv::Point2f>& members,
                         const cv::Mat& ttc) {
  std::vector<float> v;
  for (const cv::Point2f& p : members) {
    const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
    if (x < 0 || y < 0 || x >= ttc.cols || y >= ttc.rows) continue;
    const float t = ttc.at<float>(y, x);
    if (std::isfinite(t) && t > 0) v.push_back(t);
  }
  if (v.empty()) return kNaN;
  const double truth = quantile(v, 0.5);
  return std::abs(estimate_s - truth) / truth;
}

Scorecard::Scorecard(const Scenario& s, const ScoreParams& p)
    : p_(p),
      rover_(s.rover),
      hazard_m_(hazard_height_m(s)),
      reach_m_(s.nav.avoid.ttc_threshold_s * s.nav.cruise_forward * s.rover.max_speed_mps),
      half_fov_(0.5 * s.camera.hfov_deg * M_PI / 180.0),
      flow_(s.camera.height_px, p.band_rows),
      camera_(s.camera.height_px, p.band_rows) {}

void Scorecard::judge_hazards(const FrameView& v) {
  const std::vector<Rock>& rocks = v.world.rocks();
  if (in_path_.size() != rocks.size() + 1) {
    in_path_.assign(rocks.size() + 1, 0);
    avoided_.assign(rocks.size() + 1, false);
  }
  const bool avoiding = v.decision.behaviour == nav::Behaviour::kAvoid ||
                        v.decision.behaviour == nav::Behaviour::kStop;
  const Eigen::Isometry3d X_BW = v.world.rover().X_WB.inverse();
  const double half_width = 0.5 * (rover_.gauge_m + rover_.track_width_m);
  double nearest = std::numeric_limits<double>::infinity();
  frame_.hazard_in_reach = 0;
  for (const Rock& r : rocks) {
    if (r.height_m <= hazard_m_) continue;
    const Eigen::Vector3d p = X_BW * r.base;  // rover body frame: x forward, y left
    const double radius = 0.5 * r.diameter_m;
    const double ahead = p.x() - 0.5 * rover_.length_m - radius;  // front to the rock's edge
    const double dist = std::hypot(p.x(), p.y());
    const bool in_view =
        p.x() > 0 &&
        std::atan2(std::abs(p.y()), p.x()) - std::asin(std::min(1.0, radius / dist)) <= half_fov_;
    if (in_view && ahead <= p_.reach_factor * reach_m_ && ahead < nearest) {
      nearest = ahead;
      frame_.hazard_in_reach = r.id;
    }
    const size_t id = static_cast<size_t>(r.id);
    const bool in_path =
        std::abs(p.y()) < half_width + radius && ahead > -rover_.length_m && ahead <= reach_m_;
    if (in_path) {
      ++in_path_[id];
      if (avoiding) avoided_[id] = true;
    } else if (in_path_[id] > 0) {  // it left the path: was it avoided?
      missed_ += !avoided_[id];
      in_path_[id] = 0;
      avoided_[id] = false;
    }
  }
}

const FrameScore& Scorecard::add(const FrameView& v) {
  const nav::Decision& d = v.decision;
  frame_ = FrameScore{};
  CV_Assert(!v.image.depth_m.empty() && !v.image.instances.empty());
  if (rays_.empty()) rays_ = v.K.rays();
  judge_hazards(v);
  judge_triggers(d);
  if (have_prev_ && !d.flow.empty()) {
    const FlowTruth truth = flow_truth(v.K, rays_, prev_, prev_X_WC_, v.image, v.X_WC);
    const cv::Mat skyline = near_sky(prev_.instances, p_.horizon_px);
    judge_tracks(d, truth, skyline);
    // the FOE of the translation
    const std::optional<Eigen::Vector2d> foe = foe_truth(v.K, prev_X_WC_, v.X_WC);
    if (d.foe.ok && foe) {
      frame_.foe_error_px = foe_error_px(d.foe.foe, *foe);
      foe_errors_.push_back(*frame_.foe_error_px);
    }
    judge_cluster_ttc(v);
    if (p_.camera_reference) judge_camera(v, truth, skyline);
  }
  camera_skyline_ += frame_.reference_skyline;
  remember(v);
  return frame_;
}

// An alarm is the start of an avoidance manoeuvre; it is false with no hazard in reach.
void Scorecard::judge_triggers(const nav::Decision& d) {
  FrameScore& f = frame_;
  f.trigger = d.avoid.trigger >= 0;
  f.trigger_true = f.trigger && f.hazard_in_reach != 0;
  const bool avoiding = d.behaviour == nav::Behaviour::kAvoid;
  f.alarm = avoiding && !prev_avoiding_;
  prev_avoiding_ = avoiding;
  triggers_ += f.trigger;
  false_triggers_ += f.trigger && !f.trigger_true;
  alarms_ += f.alarm;
  false_alarms_ += f.alarm && f.hazard_in_reach == 0;
}

// Each tracked vector against the true flow at its start (before de-rotation).
void Scorecard::judge_tracks(const nav::Decision& d, const FlowTruth& truth,
                             const cv::Mat& skyline) {
  FrameScore& f = frame_;
  std::vector<cv::Point2f> from, to;
  const bool raw = d.tracked_from.size() == d.flow.size();
  for (size_t i = 0; i < d.flow.size(); ++i) {
    from.push_back(raw ? d.tracked_from[i] : d.flow[i].from);
    to.push_back(d.flow[i].to);
  }
  flow_errors(from, to, truth, p_.border_px, f.errors, skyline);
  std::vector<float> scored;
  std::vector<cv::Point2f> fresh = prev_fresh_;
  auto less = [](cv::Point2f a, cv::Point2f b) { return a.x < b.x || (a.x == b.x && a.y < b.y); };
  std::sort(fresh.begin(), fresh.end(), less);
  for (size_t i = 0; i < f.errors.size(); ++i) {
    const float e = f.errors[i];
    if (std::isnan(e)) continue;
    if (std::isinf(e)) {
      ++f.skyline;
      continue;
    }
    scored.push_back(e);
    flow_.add(from[i].y, e);
    const bool wrong = e > p_.wrong_px;
    f.wrong += wrong;
    if (std::binary_search(fresh.begin(), fresh.end(), from[i], less)) {
      ++f.fresh;
      f.fresh_wrong += wrong;
    }
  }
  f.scored = static_cast<int>(scored.size());
  f.median_error_px = quantile(scored, 0.5);
  fresh_ += f.fresh;
  skyline_ += f.skyline;
  fresh_wrong_ += f.fresh_wrong;
}

// Each cluster's TTC against the truth under its members, and each vector's true TTC and rock.
void Scorecard::judge_cluster_ttc(const FrameView& v) {
  const nav::Decision& d = v.decision;
  FrameScore& f = frame_;
  const double dt = d.dt_s > 0 ? d.dt_s : v.row.t_s - prev_t_;
  f.cluster_ttc_error.assign(d.clusters.size(), kNaN);
  f.true_ttc_s.clear();
  f.instance.clear();
  if (dt <= 0) return;
  const cv::Mat ttc = ttc_truth(rays_, v.image, prev_X_WC_, v.X_WC, dt);
  f.true_ttc_s.assign(d.flow.size(), kNaN);
  f.instance.assign(d.flow.size(), -1);
  for (size_t i = 0; i < d.flow.size(); ++i) {
    const int x = static_cast<int>(std::lround(d.flow[i].to.x)),
              y = static_cast<int>(std::lround(d.flow[i].to.y));
    if (x < 0 || y < 0 || x >= ttc.cols || y >= ttc.rows) continue;
    f.true_ttc_s[i] = ttc.at<float>(y, x);
    f.instance[i] = v.image.instances.at<uint16_t>(y, x);
  }
  std::vector<cv::Point2f> members;
  for (size_t c = 0; c < d.clusters.size(); ++c) {
    if (!d.clusters[c].ttc.ok) continue;
    members.clear();
    for (size_t i = 0; i < d.flow.size() && i < d.flow_cluster.size(); ++i)
      if (d.flow_cluster[i] == static_cast<int>(c)) members.push_back(d.flow[i].to);
    f.cluster_ttc_error[c] = cluster_ttc_error(d.clusters[c].ttc.value_s, members, ttc);
    if (!std::isnan(f.cluster_ttc_error[c])) ttc_errors_.push_back(f.cluster_ttc_error[c]);
  }
}

// The camera judged apart: stock OpenCV LK with fresh corners on the same two frames.
void Scorecard::judge_camera(const FrameView& v, const FlowTruth& truth, const cv::Mat& skyline) {
  FrameScore& f = frame_;
  cv::goodFeaturesToTrack(prev_.gray, ref_from_, p_.reference_corners, 0.01, 5);
  if (ref_from_.empty()) return;
  std::vector<uint8_t> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(prev_.gray, v.image.gray, ref_from_, ref_to_, status, err,
                           cv::Size(21, 21), 3);
  flow_errors(ref_from_, ref_to_, truth, p_.border_px, ref_errors_, skyline);
  for (size_t i = 0; i < ref_errors_.size(); ++i) {
    if (!status[i] || std::isnan(ref_errors_[i])) continue;
    if (std::isinf(ref_errors_[i])) {
      ++f.reference_skyline;
      continue;
    }
    camera_.add(ref_from_[i].y, ref_errors_[i]);
    ++f.reference_scored;
    f.reference_wrong += ref_errors_[i] > p_.wrong_px;
  }
}

// This frame is the next one's previous.
void Scorecard::remember(const FrameView& v) {
  const nav::Decision& d = v.decision;
  v.image.gray.copyTo(prev_.gray);
  v.image.depth_m.copyTo(prev_.depth_m);
  v.image.instances.copyTo(prev_.instances);
  prev_X_WC_ = v.X_WC;
  prev_t_ = v.row.t_s;
  const size_t n_new = static_cast<size_t>(std::max(0, d.new_corners));
  prev_fresh_.assign(
      d.corners.end() - static_cast<std::ptrdiff_t>(std::min(n_new, d.corners.size())),
      d.corners.end());
  have_prev_ = true;
}

ScoreSummary Scorecard::summary(double distance_m) const {
  ScoreSummary s;
  s.flow = flow_.overall(p_.close_px, p_.wrong_px);
  s.flow_bands = flow_.bands(p_.close_px, p_.wrong_px);
  s.has_camera = p_.camera_reference;
  s.camera = camera_.overall(p_.close_px, p_.wrong_px);
  s.camera_bands = camera_.bands(p_.close_px, p_.wrong_px);
  s.skyline = skyline_;
  s.camera_skyline = camera_skyline_;
  s.fresh = fresh_;
  s.fresh_wrong = fresh_wrong_;
  std::vector<double> foe = foe_errors_, ttc = ttc_errors_;
  s.foe_frames = static_cast<int>(foe.size());
  s.foe_median_px = quantile(foe, 0.5);
  s.foe_p90_px = quantile(foe, 0.9);
  s.ttc_clusters = static_cast<int>(ttc.size());
  s.ttc_median_rel_error = quantile(ttc, 0.5);
  s.triggers = triggers_;
  s.false_triggers = false_triggers_;
  s.alarms = alarms_;
  s.false_alarms = false_alarms_;
  s.missed_hazards = missed_;
  for (size_t id = 0; id < in_path_.size(); ++id)  // still in the path at the end
    s.missed_hazards += in_path_[id] > 0 && !avoided_[id];
  s.distance_m = distance_m;
  s.false_alarms_per_10m = distance_m > 0 ? 10.0 * false_alarms_ / distance_m : 0.0;
  return s;
}

}  // namespace roverloop::sim
