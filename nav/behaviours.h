// The paper's two behaviours and their arbiter (Fig. 3): obstacle avoidance has priority over
// target tracking; with neither active the rover cruises. Commands are normalised:
// forward in [0, 1] (fraction of the rover's top speed), turn in [-1, 1] with positive turning
// left (counter-clockwise seen from above).
#pragma once

#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "config/fields.h"
#include "nav/foe.h"
#include "nav/ttc.h"

namespace roverloop::nav {

enum class Behaviour { kCruise, kAvoid, kTrack, kStop, kHeading };
const char* to_string(Behaviour b);

struct Command {
  double forward = 0.0;  // [0, 1]
  double turn = 0.0;     // [-1, 1], + = left
};

struct AvoidParams {
  double ttc_threshold_s = 4.0;  // a cluster with a mean TTC under this is an obstacle; the
                                 // paper's threshold is relative and not published
  double turn = 1.0;             // turn command while avoiding (magnitude)
  double forward = 0.1;          // forward command while avoiding
  int hold_frames = 3;           // keep turning this many frames after the last trigger
  bool side_from_foe = true;     // left/right of the FOE (true) or of the image centre (false)
  double roi_top = 0.0;          // clusters whose centroid row, as a fraction of the height,
  double roi_bottom = 1.0;       //   lies outside [roi_top, roi_bottom] are not obstacles
  double stop_ttc_s = 0.0;       // extension: a cluster under this TTC stops the rover for good
                                 // (it waits for an operator); 0 = off, as in the paper
  int confirm_frames = 1;        // extension: a manoeuvre starts when a cluster has been under
                                 // the threshold this many frames in a row (1: at once, as in
                                 // the paper); one frame's outlier TTCs then turn nothing
  double exit_time_s = 0.0;      // extension: a cluster whose first obstacle feature leaves the
                                 // view sideways within this time, driving on as now, counts as
                                 // under the threshold: an obstacle near the corridor's edge
                                 // leaves the view before its TTC reaches the threshold, and is
                                 // then touched by the rover's flank; 0 = off, as in the paper
};

template <class V>
void visit_fields(AvoidParams& p, V& v) {
  v.field({"ttc_threshold_s", 0, 1000, "s", "cluster mean TTC under which it is avoided"},
          p.ttc_threshold_s);
  v.field({"turn", 0, 1, "", "turn command while avoiding"}, p.turn);
  v.field({"forward", 0, 1, "", "forward command while avoiding"}, p.forward);
  v.field({"hold_frames", 0, 1000, "frames", "frames to keep turning after the last trigger"},
          p.hold_frames);
  v.field({"side_from_foe", 0, 1, "", "judge left/right from the FOE, else the image centre"},
          p.side_from_foe);
  v.field({"roi_top", 0, 1, "", "top of the obstacle rows, fraction of the height"}, p.roi_top);
  v.field({"roi_bottom", 0, 1, "", "bottom of the obstacle rows, fraction of the height"},
          p.roi_bottom);
  v.field({"stop_ttc_s", 0, 1000, "s", "cluster TTC under which the rover stops (0 = never)"},
          p.stop_ttc_s);
  v.field({"confirm_frames", 1, 100, "frames", "frames in a row under the threshold to start"},
          p.confirm_frames);
  v.field({"exit_time_s", 0, 1000, "s",
           "a cluster leaving the view sideways within this time is avoided (0 = off)"},
          p.exit_time_s);
}

struct TargetParams {
  double window_px = 20.0;          // half-width of the window around the FOE kept for the target
  double turn_gain_per_px = 0.01;   // turn command per pixel of offset outside the window
  double forward = 1.0;             // forward command while tracking
  double stop_ttc_s = 3.0;          // the target is reached when its TTC falls under this
  int confirm_frames = 2;           // ... for this many frames in a row
  double support_radius_px = 30.0;  // features this close to the target measure its expansion
  int min_support = 3;              // fewer support features: TTC from the FOE instead
  double ttc_smoothing = 0.5;       // weight of the newest expansion rate (exponential average)
  int edge_margin_px = 4;           // lost when the target comes this close to the image edge
};

template <class V>
void visit_fields(TargetParams& p, V& v) {
  v.field({"window_px", 0, 1000, "px", "half-width of the window around the FOE"}, p.window_px);
  v.field({"turn_gain_per_px", 0, 1, "1/px", "turn command per pixel outside the window"},
          p.turn_gain_per_px);
  v.field({"forward", 0, 1, "", "forward command while tracking"}, p.forward);
  v.field({"stop_ttc_s", 0, 1000, "s", "target TTC at which the rover stops"}, p.stop_ttc_s);
  v.field({"confirm_frames", 1, 100, "frames", "frames under stop_ttc_s before stopping"},
          p.confirm_frames);
  v.field({"support_radius_px", 1, 1000, "px", "radius of the support features"},
          p.support_radius_px);
  v.field({"min_support", 1, 1000, "", "support features needed for the expansion TTC"},
          p.min_support);
  v.field({"ttc_smoothing", 0.01, 1, "", "weight of the newest expansion rate"}, p.ttc_smoothing);
  v.field({"edge_margin_px", 0, 100, "px", "margin at which the target counts as lost"},
          p.edge_margin_px);
}

// Heading hold: an extension of the paper (which has only obstacle avoidance and target
// tracking). With a compass or sun-sensor heading on the frame, the lowest-priority behaviour
// steers back to a goal heading when neither of the paper's behaviours is active.
struct HeadingParams {
  bool enabled = false;
  double goal_deg = 0.0;      // world heading to hold, counter-clockwise from +x
  double gain_per_rad = 1.5;  // turn command per radian of heading error
  double max_turn = 0.5;      // turn command limit
  double deadband_deg = 3.0;  // no correction within this error
  int clear_frames = 0;       // after an avoidance turn, drive straight this many frames
                              // before steering back (0: steer back at once)
};

template <class V>
void visit_fields(HeadingParams& p, V& v) {
  v.field({"enabled", 0, 1, "", "hold a goal heading when no other behaviour is active"},
          p.enabled);
  v.field({"goal_deg", -360, 360, "deg", "goal heading, counter-clockwise from +x"}, p.goal_deg);
  v.field({"gain_per_rad", 0, 100, "1/rad", "turn command per radian of error"}, p.gain_per_rad);
  v.field({"max_turn", 0, 1, "", "turn command limit"}, p.max_turn);
  v.field({"deadband_deg", 0, 90, "deg", "error under which no correction is made"},
          p.deadband_deg);
  v.field({"clear_frames", 0, 10000, "frames", "straight frames after avoiding, then heading hold"},
          p.clear_frames);
}

// The heading-hold command for a measured heading (rad); forward is the cruise command.
Command heading_command(const HeadingParams& p, double heading_rad, double forward);

// Throws std::invalid_argument naming the field when a value is out of range or
// roi_top >= roi_bottom. check_rules: the roi order only (for a caller that has checked the
// ranges).
void check(const AvoidParams& p, const std::string& prefix = "avoid");
void check_rules(const AvoidParams& p, const std::string& prefix);

// Per-cluster facts the avoidance behaviour reads.
struct ClusterView {
  cv::Point2f centroid;
  int members = 0;
  int left = 0;  // members left of the reference column
  int right = 0;
  ClusterTtc ttc;
  // time until the first of its obstacle features leaves the image sideways, driving on as now
  // (s): a feature at x moves away from the FOE at x_f, and leaves at the edge x_e when its depth
  // has shrunk by (x - x_f) / (x_e - x_f), after TTC (1 - (x - x_f) / (x_e - x_f)); infinite
  // without an FOE
  float exit_s = std::numeric_limits<float>::infinity();
};

struct AvoidState {
  bool active = false;
  int direction = 0;  // +1 turn left, -1 turn right
  int trigger = -1;   // index of the triggering cluster this frame, -1 for none
  int hold_left = 0;  // frames of hold remaining
  float trigger_ttc_s = 0.f;
  bool leaving = false;  // the trigger this frame is a cluster leaving the view (exit_time_s),
                         // not one under the TTC threshold
  bool stopped = false;  // an obstacle came under stop_ttc_s: stopped, waiting for an operator
  int streak = 0;        // frames in a row with a cluster under the threshold
};

class ObstacleAvoidance {
 public:
  // The parameters must pass check(p) (the navigator checks all of its parameters once).
  explicit ObstacleAvoidance(const AvoidParams& p);
  // Updates the state from this frame's clusters; `height` is the image height.
  void update(const std::vector<ClusterView>& clusters, int height, AvoidState& state) const;
  Command command(const AvoidState& s) const;
  const AvoidParams& params() const { return p_; }

 private:
  AvoidParams p_;
};

struct TargetState {
  bool designated = false;  // an operator gave a target
  bool tracked = false;     // its position is known in the current frame
  bool lost = false;        // it was designated and tracking failed
  bool reached = false;     // its TTC fell under stop_ttc_s: the rover stops
  cv::Point2f position;     // current image position
  cv::Point2f previous;
  float ttc_s = 0.f;
  bool ttc_ok = false;
  int support = 0;            // support features used this frame
  double rate_per_frame = 0;  // smoothed expansion rate (1 / TTC in frames)
  bool rate_init = false;
  int under_frames = 0;
  double offset_px = 0.0;  // horizontal offset from the reference column
};

class TargetTracking {
 public:
  // The parameters must pass config::check_ranges(p, "target") (the navigator checks all of its
  // parameters once).
  explicit TargetTracking(const TargetParams& p);
  // After the target point was tracked to `state.position` (or failed: `tracked` false),
  // measures its TTC from the expansion of nearby flow, or from the FOE, and sets `reached`.
  void update(const std::vector<FlowVector>& flow, const FoeResult& foe, double ref_x, double dt_s,
              const cv::Size& image, TargetState& state) const;
  Command command(const TargetState& s) const;
  const TargetParams& params() const { return p_; }

 private:
  TargetParams p_;
};

}  // namespace roverloop::nav
