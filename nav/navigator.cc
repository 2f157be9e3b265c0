#include "nav/navigator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>

namespace roverloop::nav {

void check(const NavParams& p, const std::string& prefix) {
  NavParams known;
  if (!nav_preset(p.preset, known))
    throw std::invalid_argument(prefix + ".preset = '" + p.preset + "' is not a preset; " +
                                kNavPresets);
  config::check_ranges(p, prefix);  // every field, the stages' groups included, once
  if (p.perception != "vision" && p.perception != "oracle")
    throw std::invalid_argument(prefix + ".perception = '" + p.perception +
                                "' is not a perception: vision or oracle");
  check_rules(p.corners, prefix + ".corners");
  check_rules(p.lk, prefix + ".lk");
  check_rules(p.avoid, prefix + ".avoid");
}

bool nav_preset(const std::string& name, NavParams& out) {
  NavParams p;
  if (name == "robust") {
    p.derotate.enabled = true;
    p.lk.max_fb_px = 1.0;
    p.corners.max_corners = 200;
    p.redetect_fraction = 1.0;
    p.ground.enabled = true;
    p.ground.fit_cell_px = 32;
    p.avoid.ttc_threshold_s = 3.0;
    p.avoid.confirm_frames = 2;
    p.avoid.exit_time_s = 1.4;
    p.heading.enabled = true;
    p.heading.clear_frames = 14;
  } else if (name != "paper") {
    return false;
  }
  p.preset = name;
  out = p;
  return true;
}

static NavParams checked(const NavParams& p) {
  check(p);
  return p;
}

Navigator::Navigator(const NavParams& params)
    : p_(checked(params)),
      detector_(p_.corners),
      clusterer_(p_.clusters),
      lk_(p_.lk),
      foe_(p_.foe),
      ground_(p_.ground, p_.camera),
      avoid_(p_.avoid),
      tracking_(p_.target),
      rng_(static_cast<uint64_t>(p_.seed)) {
  // every per-frame buffer at its largest size now, so that a frame allocates nothing
  const size_t n = static_cast<size_t>(p_.corners.max_corners) + 1;
  for (auto* v : {&features_, &from_, &to_, &back_, &positions_, &d_.corners, &anchors_})
    v->reserve(n);
  baseline_flow_.reserve(n);
  tracks_.reserve(n);
  next_tracks_.reserve(n);
  flow_source_.reserve(n);
  spans_.reserve(n);
  status_.reserve(n);
  back_status_.reserve(n);
  error_.reserve(n);
  back_error_.reserve(n);
  d_.flow.reserve(n);
  d_.tracked_from.reserve(n);
  d_.flow_ttc.reserve(n);
  d_.flow_cluster.reserve(n);
  d_.flow_place.reserve(n);
  const size_t k = static_cast<size_t>(p_.clusters.clusters);
  views_.reserve(k);
  ttc_scratch_.reserve(n);
  obstacle_ttc_.reserve(n);
  cttc_.reserve(k);
  d_.clusters.reserve(k);
  clusterer_.reserve(n, k, cl_);
  detector_.reserve(n, detected_);
  foe_.reserve(n);
  ground_.reserve(n);
}

void Navigator::set_target(cv::Point2f pixel) { pending_target_ = pixel; }

namespace {
using Clock = std::chrono::steady_clock;
double us_since(Clock::time_point& t0) {
  const auto t1 = Clock::now();
  const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
  t0 = t1;
  return us;
}
}  // namespace

const Decision& Navigator::step(const Frame& frame) {
  CV_Assert(!frame.gray.empty() && frame.gray.type() == CV_8UC1);
  if (p_.perception == "oracle" && !frame.given)
    throw std::invalid_argument(
        "nav.perception = oracle: the navigator needs the oracle's perception with each frame, "
        "which only the simulator's closed loop hands in (roverloop run, regress, sweep)");
  const auto start = Clock::now();
  auto t0 = start;
  Decision& d = d_;
  d.frame = frame_++;
  d.t_s = frame.t_s;
  d.flow.clear();
  flow_source_.clear();
  d.tracked_from.clear();
  d.flow_ttc.clear();
  d.flow_place.clear();
  d.flow_cluster.clear();
  d.clusters.clear();
  d.new_corners = 0;
  d.avoid.trigger = -1;
  d.times = StageTimes{};
  const cv::Size size = frame.gray.size();
  if (have_prev_ && prev_pyr_.size(0) != size) {  // a new size: start again
    have_prev_ = false;
    features_.clear();
    tracks_.clear();
  }
  d.dt_s = have_prev_ ? frame.t_s - prev_t_ : 0.0;

  cur_pyr_.build(frame.gray, p_.lk.max_level);
  d.times.pyramid_us = us_since(t0);

  const TargetState& tg = d.target;
  if (frame.given) {
    take_given(*frame.given);
  } else {
    const bool track_target = tg.designated && tg.tracked && !tg.reached && have_prev_;
    track(track_target);
    derotate(frame, track_target);
    d.times.track_us = us_since(t0);
    foe_.estimate(d.flow, d.foe);
    d.times.foe_us = us_since(t0);
    time_features(frame);
    d.times.ttc_us = us_since(t0);
  }

  cluster_and_time(frame);
  d.times.cluster_us = us_since(t0);

  arbitrate(frame);
  d.times.decide_us = us_since(t0);

  // keep the tracked features; top up with new corners when too few remain (given perception
  // brings its own features every frame)
  keep_tracks(frame.given != nullptr);
  if (!frame.given) redetect(frame.gray);
  d.corners.assign(features_.begin(), features_.end());
  d.times.detect_us = us_since(t0);

  std::swap(prev_pyr_, cur_pyr_);
  have_prev_ = true;
  prev_t_ = frame.t_s;
  std::copy_backward(past_t_.begin(), past_t_.end() - 1, past_t_.end());
  past_t_[0] = frame.t_s;
  d.times.total_us = std::chrono::duration<double, std::micro>(Clock::now() - start).count();
  return d;
}

void Navigator::track(bool track_target) {
  Decision& d = d_;
  TargetState& tg = d.target;
  from_.assign(features_.begin(), features_.end());
  if (track_target) from_.push_back(tg.position);
  if (!have_prev_ || from_.empty()) return;
  lk_.track(prev_pyr_, cur_pyr_, from_, to_, status_, error_);
  if (p_.lk.max_fb_px > 0) {  // forward-backward: a good track returns to its start
    lk_.track(cur_pyr_, prev_pyr_, to_, back_, back_status_, back_error_);
    const float max2 = static_cast<float>(p_.lk.max_fb_px * p_.lk.max_fb_px);
    for (size_t i = 0; i < features_.size(); ++i) {
      const cv::Point2f e = back_[i] - from_[i];
      if (status_[i] == TrackStatus::kOk &&
          (back_status_[i] != TrackStatus::kOk || e.dot(e) > max2))
        status_[i] = TrackStatus::kHighError;
    }
  }
  for (size_t i = 0; i < features_.size(); ++i)
    if (status_[i] == TrackStatus::kOk) {
      d.flow.push_back({from_[i], to_[i]});
      flow_source_.push_back(static_cast<int>(i));
      d.tracked_from.push_back(from_[i]);
    }
  if (track_target) {
    tg.previous = tg.position;
    tg.tracked = status_.back() == TrackStatus::kOk;
    if (tg.tracked) tg.position = to_.back();
  }
}

// The caller's features, their TTC and FOE stand for this frame's tracking and estimates.
void Navigator::take_given(const GivenPerception& g) {
  Decision& d = d_;
  CV_Assert(g.ttc.size() == g.flow.size() && g.obstacle.size() == g.flow.size());
  d.flow.assign(g.flow.begin(), g.flow.end());
  for (const FlowVector& f : g.flow) d.tracked_from.push_back(f.from);
  d.flow_ttc.assign(g.ttc.begin(), g.ttc.end());
  d.foe = g.foe;
}

// Where each start point would be after the camera's rotation alone.
void Navigator::derotate(const Frame& frame, bool track_target) {
  Decision& d = d_;
  if (!p_.derotate.enabled || !frame.gyro_radps || d.dt_s <= 0) return;
  const CameraParams& k = p_.camera;
  const cv::Vec3d w = *frame.gyro_radps * d.dt_s;
  const double angle = cv::norm(w);
  // points seen from the rotated camera: P' = R^T P, R = exp([w]x) (Rodrigues)
  Eigen::Matrix3d Rt = Eigen::Matrix3d::Identity();
  if (angle > 0)
    Rt = Eigen::AngleAxisd(angle, Eigen::Vector3d(w[0], w[1], w[2]) / angle)
             .toRotationMatrix()
             .transpose();
  auto rotate = [&](cv::Point2f& p) {
    const Eigen::Vector3d x =
        Rt * Eigen::Vector3d((p.x - k.cx_px) / k.fx_px, (p.y - k.cy_px) / k.fy_px, 1.0);
    if (x.z() <= 0) return;
    p.x = static_cast<float>(k.fx_px * x.x() / x.z() + k.cx_px);
    p.y = static_cast<float>(k.fy_px * x.y() / x.z() + k.cy_px);
  };
  for (size_t m = 0; m < d.flow.size(); ++m) {
    rotate(d.flow[m].from);
    Track& t = tracks_[flow_source_[m]];  // the older positions of the track too
    for (int j = 1; j < t.n; ++j) rotate(t.past[j]);
  }
  if (track_target) rotate(d.target.previous);
}

// Each feature's TTC: frame to frame (the paper's), or from as far back along its track as
// nav.ttc.baseline_frames allows.
void Navigator::time_features(const Frame& frame) {
  Decision& d = d_;
  if (p_.ttc.baseline_frames <= 1) {
    feature_ttc(d.flow, d.foe, d.dt_s, p_.ttc, d.flow_ttc);
    return;
  }
  if (frame.gyro_radps) {
    const double yaw = std::abs(yaw_rate(p_.camera, *frame.gyro_radps));
    straight_frames_ = yaw > p_.ttc.baseline_max_yaw_radps ? 0 : straight_frames_ + 1;
  } else {
    straight_frames_ = p_.ttc.baseline_frames;  // no gyro: no turn is known
  }
  const int longest = std::clamp(straight_frames_, 1, p_.ttc.baseline_frames);
  anchors_.clear();
  spans_.clear();
  baseline_flow_.clear();
  for (size_t m = 0; m < d.flow.size(); ++m) {
    const Track& t = tracks_[flow_source_[m]];
    const int a = std::min(t.n, longest);  // positions back, the previous one first
    anchors_.push_back(a <= 1 ? d.flow[m].from : t.past[a - 1]);
    spans_.push_back(frame.t_s - past_t_[std::max(a, 1) - 1]);
    baseline_flow_.push_back({anchors_.back(), d.flow[m].to});
  }
  // the direction of travel over the baselines is their own FOE, not this frame's: the camera's
  // velocity wanders by degrees from frame to frame as the tracks ride the ground
  foe_.estimate(baseline_flow_, baseline_foe_);
  if (!baseline_foe_.ok) {
    d.flow_ttc.assign(d.flow.size(), FeatureTtc{});
    return;
  }
  feature_ttc(d.flow, anchors_, spans_, baseline_foe_, d.dt_s, p_.ttc, d.flow_ttc);
}

// The tracked features become the next frame's, each track one position longer (the caller's
// given features start afresh every frame).
void Navigator::keep_tracks(bool given) {
  const Decision& d = d_;
  const int keep = p_.ttc.baseline_frames;
  features_.clear();
  next_tracks_.clear();
  for (size_t m = 0; m < d.flow.size(); ++m) {
    features_.push_back(d.flow[m].to);
    Track t;
    t.past[0] = d.flow[m].to;
    t.n = 1;
    if (!given && keep > 1) {
      const Track& old = tracks_[flow_source_[m]];
      t.past[1] = d.flow[m].from;  // the previous position, rotation taken out
      for (int j = 2; j < keep && j <= old.n; ++j) t.past[j] = old.past[j - 1];
      t.n = std::min(old.n + 1, keep);
    }
    next_tracks_.push_back(t);
  }
  std::swap(tracks_, next_tracks_);
}

// Entities: k-means on the tracked positions (on the first frame nothing is tracked yet), each
// cluster's TTC and its features left and right of the FOE.
void Navigator::cluster_and_time(const Frame& frame) {
  Decision& d = d_;
  const int width = frame.gray.cols;
  positions_.clear();
  for (const FlowVector& f : d.flow) positions_.push_back(f.to);
  clusterer_.cluster(positions_, rng_, cl_);
  d.flow_cluster.assign(cl_.labels.begin(), cl_.labels.end());
  // with the ground model, a cluster's TTC is that of its obstacle features only
  const std::vector<FeatureTtc>* cluster_input = &d.flow_ttc;
  if (p_.ground.enabled) {
    const double forward = frame.speed_mps ? *frame.speed_mps : p_.ground.speed_mps * last_forward_;
    d.speed_mps = camera_speed(p_.camera, forward, frame.gyro_radps ? &*frame.gyro_radps : nullptr);
    ground_.place(d.flow, d.flow_ttc, d.foe, d.speed_mps, d.flow_place, d.ground);
    if (frame.given)  // the caller knows which features lie on obstacles
      for (size_t i = 0; i < d.flow_place.size(); ++i)
        d.flow_place[i].obstacle = frame.given->obstacle[i] != 0;
    obstacle_ttc_.assign(d.flow_ttc.begin(), d.flow_ttc.end());
    for (size_t i = 0; i < obstacle_ttc_.size(); ++i)
      obstacle_ttc_[i].ok = obstacle_ttc_[i].ok && d.flow_place[i].obstacle;
    cluster_input = &obstacle_ttc_;
  }
  cluster_ttc(*cluster_input, cl_.labels, static_cast<int>(cl_.centroids.size()), p_.ttc, cttc_,
              ttc_scratch_);
  const bool foe_ref = p_.avoid.side_from_foe && d.foe.ok && d.foe.foe.x >= 0 &&
                       d.foe.foe.x < static_cast<float>(width);
  const double ref_x = foe_ref ? d.foe.foe.x : 0.5 * (width - 1);
  views_.assign(cl_.centroids.size(), ClusterView{});
  for (size_t c = 0; c < cl_.centroids.size(); ++c) {
    views_[c].centroid = cl_.centroids[c];
    views_[c].members = cl_.members[c];
    views_[c].ttc = cttc_[c];
  }
  // the side of each cluster's obstacle, and when the first of its timed features leaves the
  // view sideways (they move away from the FOE)
  const bool foe_in = d.foe.ok && d.foe.foe.x > 0 && d.foe.foe.x < static_cast<float>(width - 1);
  for (size_t i = 0; i < positions_.size(); ++i) {
    if (p_.ground.enabled && !d.flow_place[i].obstacle) continue;
    ClusterView& v = views_[cl_.labels[i]];
    const float x = positions_[i].x;
    (x < ref_x ? v.left : v.right)++;
    const FeatureTtc& t = (*cluster_input)[i];
    if (!foe_in || !t.ok) continue;
    const float fx = d.foe.foe.x;
    const float edge = x < fx ? 0.f : static_cast<float>(width - 1);
    const float remaining = std::max(0.f, 1.f - (x - fx) / (edge - fx));
    v.exit_s = std::min(v.exit_s, t.seconds * remaining);
  }
}

// The behaviours and the arbiter: avoidance first, then tracking, then heading hold or cruise.
void Navigator::arbitrate(const Frame& frame) {
  Decision& d = d_;
  TargetState& tg = d.target;
  const cv::Size size = frame.gray.size();
  avoid_.update(views_, size.height, d.avoid);
  if (pending_target_) {
    tg = TargetState{};
    tg.designated = tg.tracked = true;
    tg.position = tg.previous = *pending_target_;
    pending_target_.reset();
  } else {
    const double target_ref = d.foe.ok ? d.foe.foe.x : 0.5 * (size.width - 1);
    tracking_.update(d.flow, d.foe, target_ref, d.dt_s, size, tg);
  }
  if (d.avoid.stopped) {
    d.behaviour = Behaviour::kStop;
    d.command = {};
    d.reason = "obstacle under the stop TTC";
  } else if (tg.designated && tg.reached) {
    d.behaviour = Behaviour::kStop;
    d.command = tracking_.command(tg);
    d.reason = "target reached";
  } else if (d.avoid.active) {
    d.behaviour = Behaviour::kAvoid;
    d.command = avoid_.command(d.avoid);
    d.reason = d.avoid.trigger < 0 ? "holding the turn"
               : d.avoid.leaving   ? "cluster leaving the view sideways"
                                   : "cluster under the TTC threshold";
  } else if (tg.designated && tg.lost) {
    d.behaviour = Behaviour::kStop;
    d.command = {};
    d.reason = "target lost";
  } else if (tg.designated) {
    d.behaviour = Behaviour::kTrack;
    d.command = tracking_.command(tg);
    d.reason = "tracking the target";
  } else if (p_.heading.enabled && frame.heading_rad && have_prev_ &&
             frames_since_avoid_ < p_.heading.clear_frames) {
    d.behaviour = Behaviour::kCruise;  // drive on past the obstacle before turning back
    d.command = {p_.cruise_forward, 0.0};
    d.reason = "clearing the obstacle before heading hold";
  } else if (p_.heading.enabled && frame.heading_rad && have_prev_) {
    d.behaviour = Behaviour::kHeading;
    d.command = heading_command(p_.heading, *frame.heading_rad, p_.cruise_forward);
    d.reason = d.command.turn == 0.0 ? "on the goal heading" : "steering to the goal heading";
  } else {
    d.behaviour = Behaviour::kCruise;
    d.command = {p_.cruise_forward, 0.0};
    d.reason = !have_prev_ ? "first frame" : d.foe.ok ? "no obstacle" : "no FOE this frame";
  }
  last_forward_ = d.command.forward;
  frames_since_avoid_ = d.behaviour == Behaviour::kAvoid ? 0 : frames_since_avoid_ + 1;
  d.clusters.resize(views_.size());
  for (size_t c = 0; c < views_.size(); ++c)
    d.clusters[c] = {views_[c].centroid,
                     views_[c].members,
                     views_[c].left,
                     views_[c].right,
                     views_[c].ttc,
                     views_[c].exit_s,
                     static_cast<int>(c) == d.avoid.trigger};
}

void Navigator::redetect(const cv::Mat& gray) {
  const int max = p_.corners.max_corners;
  // a tracked target with too little support around it asks for new corners too
  const TargetState& tg = d_.target;
  const bool starved =
      tg.designated && tg.tracked && !tg.reached && tg.support < p_.target.min_support;
  if (!starved && static_cast<double>(features_.size()) >= p_.redetect_fraction * max) return;
  if (static_cast<int>(features_.size()) >= max) return;
  detector_.detect(gray, detected_, features_, max - static_cast<int>(features_.size()));
  d_.new_corners = static_cast<int>(detected_.corners.size());
  features_.insert(features_.end(), detected_.corners.begin(), detected_.corners.end());
  for (const cv::Point2f& c : detected_.corners) {
    Track t;
    t.past[0] = c;
    t.n = 1;
    tracks_.push_back(t);
  }
}

}  // namespace roverloop::nav
