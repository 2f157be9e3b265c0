// The navigator: one step per grayscale frame, the paper's pipeline in a fixed order
// (Fig. 1): track features (pyramidal LK) -> FOE -> TTC -> cluster (k-means) -> behaviours ->
// arbiter, then top the feature set up with Shi–Tomasi corners when too few remain.
// It knows nothing of where frames come from: rendered, a video file or a folder of images.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "config/fields.h"
#include "nav/behaviours.h"
#include "nav/clusterer.h"
#include "nav/corner_detector.h"
#include "nav/foe.h"
#include "nav/ground.h"
#include "nav/pyramid_lk.h"
#include "nav/ttc.h"

namespace roverloop::nav {

// De-rotation (an extension of the paper): with a gyro on the frame, each tracked feature's start
// point is moved by the camera's rotation since the previous frame, so that the FOE and the TTC
// see only the flow of the translation. Uses the intrinsics of nav.camera.
struct DerotateParams {
  bool enabled = false;  // the paper does not de-rotate
};
template <class V>
void visit_fields(DerotateParams& p, V& v) {
  v.field({"enabled", 0, 1, "", "remove the gyro-measured rotation from the flow"}, p.enabled);
}

struct NavParams {
  std::string preset = "paper";  // the values the fields start from (nav_preset)
  // what feeds the behaviours: "vision" (the navigator's own tracking, FOE, TTC and ground
  // model) or "oracle" (Frame::given: a simulator's ground truth handed in by the loop)
  std::string perception = "vision";
  CornerParams corners;
  ClusterParams clusters;
  LkParams lk;
  FoeParams foe;
  TtcParams ttc;
  AvoidParams avoid;
  TargetParams target;
  HeadingParams heading;
  DerotateParams derotate;
  CameraParams camera;
  GroundParams ground;
  double cruise_forward = 1.0;     // forward command when no behaviour is active
  double redetect_fraction = 0.7;  // top up with new corners when fewer than this fraction of
                                   // corners.max_corners are still tracked
  int seed = 0;                    // seeds the navigator's own generator (k-means start)
};

// The navigator's presets:
// - "paper": the printed method (Makhoul, Gao, Shala), these structs' defaults: no de-rotation,
//   no heading hold, every cluster in view judged by its TTC alone;
// - "robust": the paper's pipeline with its extensions on: gyro de-rotation, forward-backward
//   checked tracks, obstacles told from the ground in the rover's corridor (nav.ground, no row
//   cut), a trigger confirmed over two frames, obstacles avoided before they leave the view
//   sideways, and heading hold.
// Returns false for another name.
bool nav_preset(const std::string& name, NavParams& out);
inline constexpr const char* kNavPresets = "presets: paper, robust";

template <class V>
void visit_fields(NavParams& p, V& v) {
  config::preset_field(v, {"preset", 0, 0, "", kNavPresets}, p.preset,
                       [&p](const std::string& name) { return nav_preset(name, p); });
  v.field({"perception", 0, 0, "",
           "vision (the navigator's own) or oracle (the simulator's true flow, FOE, TTC and "
           "obstacles feed the same behaviours: the strategy's upper bound)"},
          p.perception);
  v.group("corners", p.corners);
  v.group("clusters", p.clusters);
  v.group("lk", p.lk);
  v.group("foe", p.foe);
  v.group("ttc", p.ttc);
  v.group("avoid", p.avoid);
  v.group("target", p.target);
  v.group("heading", p.heading);
  v.group("derotate", p.derotate);
  v.group("camera", p.camera);
  v.group("ground", p.ground);
  v.field({"cruise_forward", 0, 1, "", "forward command when cruising"}, p.cruise_forward);
  v.field({"redetect_fraction", 0, 1, "", "re-detect corners below this fraction tracked"},
          p.redetect_fraction);
  v.field({"seed", 0, 2147483647, "", "seed of the navigator's generator"}, p.seed);
}

// Throws std::invalid_argument naming the first bad field.
void check(const NavParams& p, const std::string& prefix = "nav");

// Perception handed in by the caller instead of the navigator's own: features with where they
// were a frame before, their TTC, whether each lies on an obstacle, and the FOE. The closed loop
// fills it from the renderer's ground truth when nav.perception = oracle, so that the behaviours
// are judged apart from the vision that usually feeds them.
struct GivenPerception {
  std::vector<FlowVector> flow;
  std::vector<FeatureTtc> ttc;    // per flow vector
  std::vector<uint8_t> obstacle;  // per flow vector: 1 on an obstacle, 0 on the ground
  FoeResult foe;
};

// One frame as a camera delivers it. No ground truth travels with it, unless `given` is set.
struct Frame {
  cv::Mat gray;  // CV_8UC1
  double t_s = 0.0;
  // The camera's mean angular rate (rad/s, camera frame: x right, y down, z forward) since the
  // previous frame, as an integrating gyro gives it; used when nav.derotate.enabled.
  std::optional<cv::Vec3d> gyro_radps;
  // A compass / sun-sensor heading (rad, counter-clockwise from world +x) for heading hold.
  std::optional<double> heading_rad;
  // Odometry: the rover's forward speed (m/s) over the interval since the previous frame, for
  // the ground model (nav.ground); without it the speed is taken from the last command.
  std::optional<double> speed_mps;
  // When set, replaces the navigator's tracking, FOE, TTC and ground model for this frame (the
  // caller keeps it alive during step()).
  const GivenPerception* given = nullptr;
};

struct ClusterInfo {
  cv::Point2f centroid;
  int members = 0;
  int left = 0, right = 0;  // members left / right of the side reference
  ClusterTtc ttc;
  float exit_s = std::numeric_limits<float>::infinity();  // ClusterView::exit_s
  bool threat = false;  // this cluster triggered avoidance this frame
};

// Wall-clock time of each stage of the last step, microseconds. Not part of the deterministic
// perception output.
struct StageTimes {
  double pyramid_us = 0, track_us = 0, foe_us = 0, ttc_us = 0, cluster_us = 0, decide_us = 0,
         detect_us = 0, total_us = 0;
};

struct Decision {
  int64_t frame = -1;
  double t_s = 0.0;
  double dt_s = 0.0;  // interval from the previous frame; 0 on the first
  Behaviour behaviour = Behaviour::kCruise;
  Command command;
  const char* reason = "";                // why this behaviour, in words
  std::vector<cv::Point2f> corners;       // the feature set after this frame's top-up
  int new_corners = 0;                    // corners detected this frame
  std::vector<FlowVector> flow;           // features tracked from the previous frame (start points
                                          // de-rotated when nav.derotate is on)
  std::vector<cv::Point2f> tracked_from;  // per flow vector: its start point as tracked
  std::vector<FeatureTtc> flow_ttc;       // per flow vector
  std::vector<FeaturePlace> flow_place;   // per flow vector when nav.ground is on, else empty
  double speed_mps = 0.0;                 // the camera's speed from odometry (the ground's prior)
  GroundFit ground;                       // the ground model's fit, when nav.ground is on
  std::vector<int> flow_cluster;          // per flow vector
  std::vector<ClusterInfo> clusters;
  FoeResult foe;
  AvoidState avoid;
  TargetState target;
  StageTimes times;
};

class Navigator {
 public:
  explicit Navigator(const NavParams& params);

  // Designates a target at a pixel of the next frame stepped (an operator's click).
  void set_target(cv::Point2f pixel);

  // Processes one frame. Frames must keep one size; a new size restarts tracking.
  const Decision& step(const Frame& frame);

  const Decision& last() const { return d_; }
  const NavParams& params() const { return p_; }

 private:
  // The stages of step(), in order; each fills its part of d_.
  void track(bool track_target);                         // LK from the previous frame (+ target)
  void derotate(const Frame& frame, bool track_target);  // the gyro's rotation taken out
  void take_given(const GivenPerception& g);             // the caller's perception instead
  void time_features(const Frame& frame);                // each feature's TTC
  void cluster_and_time(const Frame& frame);             // k-means, ground places, cluster TTCs
  void arbitrate(const Frame& frame);  // behaviours: avoid > track > heading > cruise
  void keep_tracks(bool given);        // features_ and tracks_ for the next frame
  void redetect(const cv::Mat& gray);

  NavParams p_;
  CornerDetector detector_;
  Clusterer clusterer_;
  PyramidLk lk_;
  FoeEstimator foe_;
  GroundModel ground_;
  ObstacleAvoidance avoid_;
  TargetTracking tracking_;
  std::mt19937_64 rng_;

  Pyramid prev_pyr_, cur_pyr_;
  bool have_prev_ = false;
  double prev_t_ = 0.0;
  int64_t frame_ = 0;
  int frames_since_avoid_ = 1 << 20;  // frames since the last avoidance frame
  std::optional<cv::Point2f> pending_target_;

  std::vector<cv::Point2f> features_;  // positions in the previous frame
  // each feature's track, parallel to features_: past[j] is where it was j frames before the
  // previous frame, its rotation since taken out; n positions held (at most ttc.baseline_frames)
  struct Track {
    std::array<cv::Point2f, kMaxTtcBaseline> past;
    int n = 0;
  };
  std::vector<Track> tracks_, next_tracks_;
  std::array<double, kMaxTtcBaseline> past_t_{};  // past_t_[j]: the time of the frame past[j]
  std::vector<int> flow_source_;                  // per flow vector: its index in features_
  std::vector<cv::Point2f> anchors_;              // per flow vector: its TTC baseline's start
  std::vector<double> spans_;                     // and that baseline's duration, seconds
  std::vector<FlowVector> baseline_flow_;         // per flow vector: anchor -> now
  FoeResult baseline_foe_;                        // the FOE of baseline_flow_
  int straight_frames_ = 0;  // frame intervals since the gyro last turned faster than
                             // ttc.baseline_max_yaw_radps, this one included
  // scratch, reused every frame
  std::vector<cv::Point2f> from_, to_, back_, positions_;
  std::vector<TrackStatus> status_, back_status_;
  std::vector<float> error_, back_error_;
  std::vector<ClusterView> views_;
  CornerResult detected_;
  ClusterResult cl_;
  std::vector<ClusterTtc> cttc_;
  std::vector<FeatureTtc> obstacle_ttc_;  // flow_ttc with the features that are not obstacles off
  std::vector<float> ttc_scratch_;
  double last_forward_ = 0.0;  // the forward command of the previous frame
  Decision d_;
};

}  // namespace roverloop::nav
