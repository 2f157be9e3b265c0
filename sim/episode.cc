#include "sim/episode.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <sstream>

#include "config/fields.h"
#include "sim/attitude_sensors.h"
#include "sim/oracle.h"
#include "sim/random.h"

namespace roverloop::sim {

void check(const Scenario& s, bool episode) {
  check(static_cast<const WorldScenario&>(s));
  nav::check(s.nav, "nav");
  config::check_ranges(s.goal, "goal");
  config::check_ranges(s.limits, "limits");
  config::check_ranges(s.loop, "loop");
  if (const double mb = estimated_memory_mb(s); mb > s.limits.memory_mb) {
    const double side = s.world.terrain.size_m / s.world.terrain.spacing_m + 1;
    char what[320];
    std::snprintf(what, sizeof what,
                  "world.terrain: %g m at %g m spacing is %.1f million height cells; an episode "
                  "would need about %.0f MB (docs/measured.md), over limits.memory_mb = %g: use "
                  "a smaller size_m or a coarser spacing_m, or raise limits.memory_mb",
                  s.world.terrain.size_m, s.world.terrain.spacing_m, side * side / 1e6, mb,
                  s.limits.memory_mb);
    throw std::invalid_argument(what);
  }
  if (!episode) return;
  const std::string& k = s.goal.kind;
  if (k.empty())
    throw std::invalid_argument(
        "goal.kind is required: circle, line, distance, target or stop (see scenarios/)");
  if (k != "circle" && k != "line" && k != "distance" && k != "target" && k != "stop")
    throw std::invalid_argument("goal.kind = " + k +
                                " is not a goal: use circle, line, distance, target or stop");
  if (k == "target") {
    const auto& rocks = s.world.rocks.explicit_rocks;
    if (s.goal.target_rock < 1 || s.goal.target_rock > static_cast<int>(rocks.size()))
      throw std::invalid_argument("goal.target_rock = " + std::to_string(s.goal.target_rock) +
                                  " must name an explicit rock: 1 .. " +
                                  std::to_string(rocks.size()) + " (world.rocks.explicit)");
  }
  const DriveParams& dr = s.drive;
  if (dr.mode != "navigator" && dr.mode != "script" && dr.mode != "python")
    throw std::invalid_argument("drive.mode = " + dr.mode +
                                " is not a mode: navigator, script or python");
  if (dr.mode == "python" && dr.python.find(':') == std::string::npos)
    throw std::invalid_argument(
        "drive.mode = python needs drive.python: 'module:function', "
        "e.g. 'darker_half:policy' (examples/darker_half.py)");
  if (dr.mode == "python" && (k == "target" || k == "stop"))
    throw std::invalid_argument("goal.kind = " + k +
                                " needs the navigator's target tracking or stop, which a "
                                "Python driver does not report: use circle, line or distance "
                                "with drive.mode = python");
  if (s.nav.perception == "oracle" && dr.mode == "python")
    throw std::invalid_argument(
        "nav.perception = oracle feeds the built-in navigator's behaviours, which a Python "
        "driver replaces: use drive.mode = navigator");
  if (s.nav.perception == "oracle" && k == "target")
    throw std::invalid_argument(
        "goal.kind = target needs the navigator to track the target in the image, which the "
        "oracle (nav.perception = oracle) does not do: use nav.perception = vision");
  if (dr.mode == "script" && dr.script.empty())
    throw std::invalid_argument("drive.mode = script needs drive.script commands");
  for (size_t i = 1; i < dr.script.size(); ++i)
    if (dr.script[i].t_s <= dr.script[i - 1].t_s)
      throw std::invalid_argument("drive.script[" + std::to_string(i) +
                                  "].t_s must be later than the command before it");
  if (k == "stop" && s.nav.avoid.stop_ttc_s <= 0)
    throw std::invalid_argument("goal.kind = stop needs nav.avoid.stop_ttc_s > 0");
  const bool rates = has_rate_bounds(s.expect);
  if (rates && s.expect.seeds.empty())
    throw std::invalid_argument("expect: rate bounds need expect.seeds (A..B)");
  if (!s.expect.seeds.empty() && !rates)
    throw std::invalid_argument(
        "expect.seeds needs a rate bound: success_rate, collision_rate or false_alarms_per_10m "
        "{min: ..., max: ...}");
  if (rates && !s.expect.outcome.empty())
    throw std::invalid_argument(
        "expect: give either outcome (one seed) or rate bounds over seeds, not both");
  const std::vector<int> seeds = expected_seeds(s.expect), base = baseline_seeds(s.expect);
  if (!s.expect.baseline_seeds.empty() &&
      (seeds.empty() || base.front() > seeds.front() || base.back() < seeds.back()))
    throw std::invalid_argument("expect.baseline_seeds = '" + s.expect.baseline_seeds +
                                "' must contain expect.seeds = '" + s.expect.seeds +
                                "' (the gate's episodes are compared seed by seed)");
  for (const RateBound* b : {&s.expect.success_rate, &s.expect.collision_rate})
    if (b->min > 1 || b->max > 1)
      throw std::invalid_argument("expect: success_rate and collision_rate bounds lie in 0 .. 1");
  for (const std::string& o : expected_outcomes(s.expect)) {
    bool known = false;
    for (const char* name : kOutcomes) known |= o == name;
    if (!known)
      throw std::invalid_argument("expect.outcome: '" + o +
                                  "' is not an outcome: success, collision, timeout, stuck, "
                                  "tipped, target_lost, stopped_short or sim_error");
  }
}

double estimated_memory_mb(const Scenario& s) {
  // peak RSS of 1 s episodes of open_plain at 30, 60 and 120 m (0.1 m): 293, 398 and 739 MB
  constexpr double kBaseMb = 280, kBytesPerCell = 320;
  const double side = s.world.terrain.size_m / s.world.terrain.spacing_m + 1;
  return kBaseMb + side * side * kBytesPerCell / (1 << 20);
}

std::vector<std::string> expected_outcomes(const ExpectParams& e) {
  std::vector<std::string> v;
  std::stringstream alts(e.outcome);
  for (std::string o; std::getline(alts, o, '|');) v.push_back(o);
  return v;
}

namespace {

std::vector<int> seed_range(const char* field, const std::string& text) {
  std::vector<int> v;
  if (text.empty()) return v;
  const size_t dots = text.find("..");
  long lo = -1, hi = -1;
  try {
    size_t ua = 0, ub = 0;
    const std::string a = text.substr(0, dots), b = text.substr(dots + 2);
    lo = std::stol(a, &ua);
    hi = std::stol(b, &ub);
    if (dots == std::string::npos || ua != a.size() || ub != b.size()) lo = -1;
  } catch (const std::exception&) {
    lo = -1;
  }
  if (lo < 0 || hi < lo || hi > 2147483647 || hi - lo >= 100000)
    throw std::invalid_argument(std::string(field) + " = '" + text +
                                "' is not a seed range: write A..B with 0 <= A <= B (at most "
                                "100000 seeds)");
  for (long i = lo; i <= hi; ++i) v.push_back(static_cast<int>(i));
  return v;
}

}  // namespace

std::vector<int> expected_seeds(const ExpectParams& e) {
  return seed_range("expect.seeds", e.seeds);
}

std::vector<int> baseline_seeds(const ExpectParams& e) {
  return e.baseline_seeds.empty() ? expected_seeds(e)
                                  : seed_range("expect.baseline_seeds", e.baseline_seeds);
}

bool has_rate_bounds(const ExpectParams& e) {
  for (const RateBound* b : {&e.success_rate, &e.collision_rate, &e.false_alarms_per_10m})
    if (b->min >= 0 || b->max >= 0) return true;
  return false;
}

bool outcome_expected(const ExpectParams& e, const std::string& outcome) {
  for (const std::string& o : expected_outcomes(e))
    if (o == outcome) return true;
  return false;
}

double footprint_gap(const Eigen::Isometry3d& X_BW, const RoverParams& r, const Rock& rock) {
  const Eigen::Vector3d p = X_BW * rock.base;
  const double dx = std::max(0.0, std::abs(p.x()) - 0.5 * r.length_m);
  const double dy = std::max(0.0, std::abs(p.y()) - 0.5 * (r.gauge_m + r.track_width_m));
  return std::hypot(dx, dy) - 0.5 * rock.diameter_m;
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

Eigen::Vector3d euler_deg(const Eigen::Isometry3d& X) {  // yaw, pitch, roll (z-y-x)
  const Eigen::Matrix3d R = X.rotation();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  return Eigen::Vector3d(yaw, pitch, roll) * 180.0 / M_PI;
}

}  // namespace

// The loop's state between frames: the world, the camera and what the outcomes need.
struct Episode::Loop {
  Loop(const Scenario& s, Renderer::Outputs o)
      : wall0(Clock::now()),
        world(s),
        camera(s.camera, world, derive_seed(static_cast<uint64_t>(s.seed), "camera")),
        attitude(s.rover.sensors, static_cast<uint64_t>(s.seed)),
        outputs(o),
        scripted(s.drive.mode == "script") {}
  Clock::time_point wall0;  // before the world is built: set-up counts in the wall time
  World world;
  Renderer camera;
  AttitudeSensors attitude;  // the gyro and heading the navigator reads
  Renderer::Outputs outputs;
  bool scripted;  // drive.script drives the tracks
  struct Pending {
    int64_t apply_tick;
    nav::Command command;
  };
  std::deque<Pending> pending;
  nav::Command command{};  // held between decisions
  nav::Behaviour last_behaviour = nav::Behaviour::kCruise;
  size_t next_script = 0;
  Eigen::Isometry3d X_BC, prev_X_WC;
  double prev_frame_t = 0, prev_odo_m = 0, hazard = 0, min_gap = 0;
  int64_t tick = 0, next_frame_tick = 0, rest_since = -1, max_ticks = 0, latency = 0,
          rest_ticks = 0;
  Eigen::Vector2d start_xy, last_xy;
  std::vector<const Rock*> hazards;
  const Rock* target = nullptr;
  bool nav_stopped = false, target_reached = false;
  double t_physics = 0, t_render = 0;
};

Episode::Episode(const Scenario& s, Renderer::Outputs outputs) : s_(s) {
  check(s_, true);
  loop_ = std::make_unique<Loop>(s_, outputs);
  Loop& L = *loop_;
  res_.gl_info = L.camera.gl_info();
  nav_params_ = s_.nav;
  const World& world = L.world;
  L.X_BC = camera_in_body(s_.camera);
  {  // in the loop the navigator assumes the simulated camera: its intrinsics and height
    const Intrinsics& K = L.camera.intrinsics();
    auto& c = nav_params_.camera;
    c.fx_px = K.fx;
    c.fy_px = K.fy;
    c.cx_px = K.cx;
    c.cy_px = K.cy;
    const Eigen::Vector3d p = (world.rover().X_WB * L.X_BC).translation();
    c.height_m = std::max(0.01, p.z() - world.terrain().height(p.x(), p.y()));
    c.tilt_deg = s_.camera.tilt_deg;
    c.lever_m = s_.camera.mount_x_m;  // the body frame's origin is the turning centre
  }
  L.hazard = hazard_height_m(s_);
  const double rate = s_.physics.rate_hz;
  L.max_ticks = static_cast<int64_t>(std::llround(s_.limits.max_time_s * rate));
  L.latency = static_cast<int64_t>(std::llround(s_.loop.nav_latency_s * rate));
  L.rest_ticks = static_cast<int64_t>(std::llround(s_.limits.rest_time_s * rate));
  for (const Rock& r : world.rocks())
    if (r.height_m > L.hazard) L.hazards.push_back(&r);
  L.min_gap = std::numeric_limits<double>::infinity();
  L.start_xy = L.last_xy = world.rover().X_WB.translation().head<2>();
  X_WC_ = L.prev_X_WC = world.rover().X_WB * L.X_BC;

  follow_script();
  capture();  // frame 0, also when the target is not in it (a driver sees why)
  // target goal: the rock's top, projected into the first frame, is the operator's click
  if (s_.goal.kind == "target") {
    L.target = &world.rocks()[s_.goal.target_rock - 1];
    const Eigen::Vector3d pc =
        X_WC_.inverse() * (L.target->base + Eigen::Vector3d(0, 0, 0.5 * L.target->height_m));
    const Eigen::Vector2d q = L.camera.intrinsics().project(pc);
    if (pc.z() <= 0 || q.x() < 0 || q.y() < 0 || q.x() > s_.camera.width_px - 1 ||
        q.y() > s_.camera.height_px - 1) {
      end("target_lost", "the target rock is not in the first frame");
      return;
    }
    target_click_ = cv::Point2f(static_cast<float>(q.x()), static_cast<float>(q.y()));
  }
}

Episode::~Episode() = default;

const World& Episode::world() const { return loop_->world; }
const Intrinsics& Episode::intrinsics() const { return loop_->camera.intrinsics(); }

void Episode::follow_script() {  // the script drives; a driver still sees and logs every frame
  Loop& L = *loop_;
  if (!L.scripted) return;
  const double t = L.world.time_s();
  while (L.next_script < s_.drive.script.size() && s_.drive.script[L.next_script].t_s <= t) {
    L.command = {s_.drive.script[L.next_script].forward, s_.drive.script[L.next_script].turn};
    ++L.next_script;
  }
}

void Episode::capture() {  // the camera's frame on its tick, and the sensors that go with it
  Loop& L = *loop_;
  const RoverState& st = L.world.rover();
  const double t = L.world.time_s();
  X_WC_ = st.X_WB * L.X_BC;
  const auto r0 = Clock::now();
  L.camera.capture(st.X_WB, image_, L.outputs);  // motion blur over the ticks before this one
  L.t_render += seconds(Clock::now() - r0);
  sensors_ = nav::Frame{};
  sensors_.gray = image_.gray;
  sensors_.t_s = t;
  if (frame_ > 0) {  // the integrating gyro: the camera's rotation since the last frame
    const double dt = t - L.prev_frame_t;
    const Eigen::AngleAxisd rot(L.prev_X_WC.linear().transpose() * X_WC_.linear());
    const Eigen::Vector3d w = L.attitude.gyro(rot.axis() * rot.angle() / dt, dt);
    sensors_.gyro_radps = cv::Vec3d(w.x(), w.y(), w.z());
    // wheel odometry: the belts' mean travel since the last frame (slip included)
    sensors_.speed_mps =
        0.5 * (st.odo_left_m + st.odo_right_m - L.prev_odo_m) / (t - L.prev_frame_t);
  }
  L.prev_odo_m = st.odo_left_m + st.odo_right_m;
  L.prev_X_WC = X_WC_;
  L.prev_frame_t = t;
  sensors_.heading_rad = L.attitude.heading(st.yaw());
}

const TrajectoryRow& Episode::decide(const nav::Decision& d) {
  if (decided_) throw std::logic_error("Episode::decide: once per frame, then advance()");
  decided_ = true;
  Loop& L = *loop_;
  const RoverState& st = L.world.rover();
  const double t = L.world.time_s();
  const bool scripted = L.scripted;
  if (!scripted) L.pending.push_back({L.tick + L.latency, d.command});
  if (d.behaviour == nav::Behaviour::kAvoid && L.last_behaviour != nav::Behaviour::kAvoid)
    ++res_.metrics.avoidance_manoeuvres;
  L.last_behaviour = d.behaviour;
  L.nav_stopped = d.avoid.stopped;
  L.target_reached = d.target.reached;
  if (L.target && d.target.designated && d.target.lost && !d.target.reached && !done())
    end("target_lost", "the navigator lost the target at t = " + std::to_string(t) + " s");
  const Eigen::Isometry3d X_BW = st.X_WB.inverse();
  for (const Rock* r : L.hazards)
    L.min_gap = std::min(L.min_gap, footprint_gap(X_BW, s_.rover, *r));

  TrajectoryRow row;
  row.frame = frame_;
  row.t_s = t;
  row.x_m = st.X_WB.translation().x();
  row.y_m = st.X_WB.translation().y();
  row.z_m = st.X_WB.translation().z();
  const Eigen::Vector3d e = euler_deg(st.X_WB);
  row.yaw_deg = e[0];
  row.pitch_deg = e[1];
  row.roll_deg = e[2];
  row.speed_mps = st.v_W.head<2>().norm();
  row.cmd_forward = scripted ? L.command.forward : d.command.forward;
  row.cmd_turn = scripted ? L.command.turn : d.command.turn;
  row.belt_left_mps = st.belt_left_mps;
  row.belt_right_mps = st.belt_right_mps;
  row.behaviour = d.behaviour;
  res_.trajectory.push_back(row);
  return res_.trajectory.back();
}

FrameView Episode::view(const nav::Decision& d) const {
  if (!decided_) throw std::logic_error("Episode::view: after decide()");
  return {loop_->world, image_, d, X_WC_, res_.trajectory.back(), loop_->camera.intrinsics()};
}

void Episode::end(const char* outcome, std::string cause) {
  res_.outcome = outcome;
  res_.cause = std::move(cause);
  wall_s_ = seconds(Clock::now() - loop_->wall0);  // the episode's wall time stops here
}

bool Episode::advance() {
  Loop& L = *loop_;
  World& world = L.world;
  const RoverParams& rp = s_.rover;
  const double rate = s_.physics.rate_hz;
  if (done()) return false;
  if (!decided_) throw std::logic_error("Episode::advance: decide() the current frame first");
  decided_ = false;
  ++frame_;
  L.next_frame_tick = static_cast<int64_t>(std::llround(frame_ * rate / s_.camera.fps));
  while (!done()) {
    // the track controller: the decision due now, mapped to belt set-points
    while (!L.pending.empty() && L.pending.front().apply_tick <= L.tick) {
      L.command = L.pending.front().command;
      L.pending.pop_front();
    }
    const double v = rp.max_speed_mps;
    const double turn = s_.loop.turn_ratio * L.command.turn;
    world.set_tracks(std::clamp(v * (L.command.forward - turn), -v, v),
                     std::clamp(v * (L.command.forward + turn), -v, v));
    const auto p0 = Clock::now();
    world.step();
    L.t_physics += seconds(Clock::now() - p0);
    L.camera.advance(world.rover().X_WB);

    // outcomes, the world's first
    const RoverState& now = world.rover();
    const Eigen::Vector3d pos = now.X_WB.translation();
    const double tn = world.time_s();
    if (!pos.allFinite() || !now.v_W.allFinite() || std::abs(pos.z()) > 1e3) {
      end("sim_error", "non-finite or runaway rover state at t = " + std::to_string(tn) + " s");
      break;
    }
    const Eigen::Vector2d xy = pos.head<2>();
    res_.metrics.distance_m += (xy - L.last_xy).norm();
    L.last_xy = xy;
    for (const ContactEvent& c : world.contacts())
      if (c.rock_height_m > L.hazard) {
        res_.collision_rock = c.rock_id;
        L.min_gap = std::min(L.min_gap, 0.0);
        std::ostringstream os;
        os << "touched rock " << c.rock_id << " (" << c.rock_height_m << " m tall, hazard "
           << L.hazard << " m) at t = " << tn << " s";
        end("collision", os.str());
        break;
      }
    if (done()) break;
    if (now.tipped) {
      end("tipped",
          "tilt " + std::to_string(now.tilt_deg) + " deg at t = " + std::to_string(tn) + " s");
      break;
    }
    const bool at_rest = now.v_W.head<2>().norm() < s_.limits.rest_speed_mps;
    L.rest_since = at_rest ? (L.rest_since < 0 ? L.tick : L.rest_since) : -1;
    const bool rested = L.rest_since >= 0 && L.tick - L.rest_since >= L.rest_ticks;
    const GoalParams& g = s_.goal;
    if (g.kind == "circle" && (xy - Eigen::Vector2d(g.x_m, g.y_m)).norm() <= g.radius_m) {
      end("success", "reached the goal circle");
    } else if (g.kind == "line" &&
               (xy - Eigen::Vector2d(g.x_m, g.y_m))
                       .dot(Eigen::Vector2d(std::cos(g.heading_deg * M_PI / 180),
                                            std::sin(g.heading_deg * M_PI / 180))) >= 0) {
      end("success", "crossed the goal line");
    } else if (g.kind == "distance" && res_.metrics.distance_m >= g.distance_m) {
      end("success", "drove the goal distance");
    } else if (g.kind == "target" && L.target_reached && rested) {
      const double gap = footprint_gap(now.X_WB.inverse(), rp, *L.target);
      std::ostringstream os;
      os << "stopped " << gap << " m from the target's edge (goal: within " << g.stop_within_m
         << " m)";
      end(gap <= g.stop_within_m ? "success" : "stopped_short", os.str());
    } else if (g.kind == "stop" && L.nav_stopped && rested) {
      end("success", "stopped in front of the obstacle");
    } else if (now.stuck) {
      end("stuck", "no progress for " + config::number_text(rp.stuck_time_s, 6) +
                       " s at t = " + config::number_text(tn, 6) + " s");
    } else if (L.tick + 1 >= L.max_ticks) {
      end("timeout", "no outcome within " + config::number_text(s_.limits.max_time_s, 6) + " s");
    }
    if (done()) break;
    ++L.tick;
    follow_script();
    if (L.tick == L.next_frame_tick) {
      capture();
      return true;
    }
  }
  return false;
}

EpisodeResult Episode::result() const {
  const Loop& L = *loop_;
  EpisodeResult res = res_;
  Metrics& m = res.metrics;
  res.end_time_s = L.world.time_s();
  m.duration_s = res.end_time_s;
  m.frames = static_cast<int64_t>(res.trajectory.size());
  const double straight = (L.last_xy - L.start_xy).norm();
  m.path_ratio = straight > 1e-6 ? m.distance_m / straight : 0.0;
  m.speed_m_per_h = m.duration_s > 0 ? m.distance_m / m.duration_s * 3600.0 : 0.0;
  m.min_clearance_m = std::isfinite(L.min_gap) ? std::max(0.0, L.min_gap) : -1.0;
  Timing& tm = res.timing;
  tm.wall_s = done() ? wall_s_ : seconds(Clock::now() - L.wall0);
  tm.physics_s = L.t_physics;
  tm.render_s = L.t_render;
  tm.nav_s = t_nav_;
  tm.realtime_factor = tm.wall_s > 0 ? m.duration_s / tm.wall_s : 0.0;
  tm.light_cached = L.camera.light_cached();
  tm.nav_ms_per_frame = m.frames > 0 ? 1e3 * t_nav_ / static_cast<double>(m.frames) : 0.0;
  return res;
}

EpisodeResult run_episode(const Scenario& s, const FrameObserver& observer,
                          const std::function<void(double)>& progress, Renderer::Outputs outputs,
                          const Policy& policy) {
  if (s.drive.mode == "python" && !policy)
    throw std::invalid_argument(
        "drive.mode = python needs a Python policy: run the scenario with `roverloop run` (it "
        "calls drive.python), or step it with roverloop.Episode");
  // the oracle reads each frame's depth and ids
  const bool oracle = s.nav.perception == "oracle";
  Episode ep(s, oracle ? Renderer::Outputs::kGroundTruth : outputs);
  if (ep.done()) return ep.result();  // the target was not in the first frame
  nav::Navigator navigator(ep.nav_params());
  if (const auto click = ep.target_click()) navigator.set_target(*click);
  nav::Decision external;
  std::optional<Oracle> truth;
  nav::GivenPerception given;
  nav::Frame frame;
  Eigen::Isometry3d prev_X_WC = ep.X_WC();
  double prev_t = ep.sensors().t_s;
  if (oracle) truth.emplace(s, ep.intrinsics(), ep.world());
  do {
    const auto n0 = Clock::now();
    const nav::Decision* d = &external;
    if (policy) {
      external.command = policy(ep.sensors(), ep.image());
    } else if (truth) {  // the behaviours on the ground truth of the camera's last motion
      frame = ep.sensors();
      truth->perceive(ep.image(), prev_X_WC, ep.X_WC(), frame.t_s - prev_t, given);
      frame.given = &given;
      d = &navigator.step(frame);
      prev_X_WC = ep.X_WC();
      prev_t = frame.t_s;
    } else {
      d = &navigator.step(ep.sensors());
    }
    ep.add_driver_time(seconds(Clock::now() - n0));
    const TrajectoryRow& row = ep.decide(*d);
    if (observer && !observer(ep.view(*d)) && !ep.done())
      ep.end("timeout",
             "the observer ended the episode after " + std::to_string(row.frame + 1) + " frames");
    if (progress) progress(row.t_s);
  } while (!ep.done() && ep.advance());
  return ep.result();
}

}  // namespace roverloop::sim
