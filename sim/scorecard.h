// The perception scorecard: every stage of the navigator judged against the ground truth the
// renderer already has, frame by frame and summed over an episode, so that a failure can be
// put down to a stage (docs/scorecard.md):
// - tracking: each LK vector against the true flow at its start point (median, p90, shares
//   over 1 and 3 px), overall and per band of image rows; the share of fresh corners whose
//   first track is wrong (corners on texture that does not track);
// - the FOE against the true FOE of the camera's translation, in pixels;
// - each cluster's TTC against the true TTC of the surface under its members (relative);
// - each avoidance trigger judged true or false: was a hazard rock in view within reach?
//   and hazard rocks that came into the rover's path within reach with no avoidance (missed).
// The same flow statistics for stock OpenCV (fresh Shi-Tomasi corners every frame, pyramidal
// LK 21x21, 3 levels) on the same frames judge the camera apart from the navigator.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "nav/navigator.h"
#include "sim/episode.h"
#include "sim/ground_truth.h"

namespace roverloop::sim {

struct ScoreParams {
  int band_rows = 40;         // flow statistics per band of this many image rows
  double border_px = 10.0;    // vectors whose true end point lies closer than this to the image
                              // edge are not scored: tracks that leave the image are a
                              // tracker's border effect, not the camera's or the method's
  int horizon_px = 10;        // vectors starting this close to the sky (an LK window's half side)
                              // are scored apart: the pattern in their window is the skyline,
                              // which slides over the ground and has no true flow of its own
  double close_px = 1.0;      // the finer error threshold
  double wrong_px = 3.0;      // a vector this far from the true flow is wrong (red in the overlay)
  double reach_factor = 1.5;  // a trigger is true when a hazard rock in view lies within this
                              // many times the TTC threshold's distance (threshold x cruise speed)
  bool camera_reference = true;  // also score stock OpenCV LK on the same frames
  int reference_corners = 300;   // stock LK: corners per frame (goodFeaturesToTrack)
};

// Errors (px) of flow vectors collected by image band, for medians and quantiles.
class FlowStats {
 public:
  FlowStats(int height, int band_rows);
  void add(float y, float error_px);
  void merge(const FlowStats& other);
  struct Band {
    int row0 = 0, row1 = 0;  // rows [row0, row1)
    size_t vectors = 0;
    double median_px = 0, p90_px = 0;
    double over_close = 0, over_wrong = 0;  // shares of the vectors
  };
  Band overall(double close_px, double wrong_px) const;
  std::vector<Band> bands(double close_px, double wrong_px) const;

 private:
  int band_rows_;
  std::vector<std::vector<float>> by_band_;
};

// The true flow at a sub-pixel start point (bilinear over the four pixels around it when all
// four are valid, the nearest pixel's when only it is); none where the truth is unknown.
std::optional<cv::Point2f> true_flow_at(const FlowTruth& truth, cv::Point2f p);

// Error (px) of each vector (from, to) against the true flow; NaN where it is not scored: no
// truth at its start, or the true end point within border_px of the image edge.
// `apart` (CV_8U, optional): vectors starting where it is non-zero get +inf (scored apart).
void flow_errors(const std::vector<cv::Point2f>& from, const std::vector<cv::Point2f>& to,
                 const FlowTruth& truth, double border_px, std::vector<float>& out,
                 const cv::Mat& apart = {});

// Pixels within r (Chebyshev) of the sky in an instance image: CV_8U, 255 there.
cv::Mat near_sky(const cv::Mat& instances, int r);

// Distance (px) between an estimated and the true FOE.
double foe_error_px(cv::Point2f estimate, const Eigen::Vector2d& truth);

// Relative error |estimate - truth| / truth of a cluster's TTC, the truth being the median true
// TTC at its members' current positions; NaN when there is no finite truth there.
double cluster_ttc_error(double estimate_s, const std::vector<cv::Point2f>& members,
                         const cv::Mat& ttc_truth);

struct FrameScore {
  std::vector<float> errors;  // per decision.flow vector, NaN where not scored, +inf at the
                              // skyline (scored apart)
  int scored = 0, wrong = 0;
  double median_error_px = 0;
  int fresh = 0, fresh_wrong = 0;  // vectors from corners detected in the previous frame
  std::optional<double> foe_error_px;
  std::vector<double> cluster_ttc_error;  // per cluster, NaN where not scored
  std::vector<float> true_ttc_s;          // per decision.flow vector: the true TTC at its end
                                          // point (NaN: none; +inf: receding or static)
  std::vector<int> instance;  // per decision.flow vector: the instance id at its end point
                              // (terrain 0, rocks 1..n; -1 outside the image)
  bool trigger = false;       // a cluster triggered avoidance this frame
  bool trigger_true = false;  // ... and a hazard rock was in view within reach
  bool alarm = false;         // this frame starts an avoidance manoeuvre
  int hazard_in_reach = 0;    // id of the nearest hazard rock in view within reach (0: none)
  int reference_scored = 0, reference_wrong = 0;  // stock OpenCV LK on the same frames
  int skyline = 0, reference_skyline = 0;         // vectors scored apart at the skyline
};

struct ScoreSummary {
  FlowStats::Band flow;  // the navigator's vectors
  std::vector<FlowStats::Band> flow_bands;
  FlowStats::Band camera;  // stock OpenCV LK (camera_reference)
  std::vector<FlowStats::Band> camera_bands;
  bool has_camera = false;
  int skyline = 0, camera_skyline = 0;  // vectors left out of the flow statistics at the skyline
  int fresh = 0, fresh_wrong = 0;
  int foe_frames = 0;
  double foe_median_px = 0, foe_p90_px = 0;
  int ttc_clusters = 0;
  double ttc_median_rel_error = 0;
  int triggers = 0, false_triggers = 0;  // frames
  int alarms = 0, false_alarms = 0;      // avoidance manoeuvres, judged at their first trigger
  int missed_hazards = 0;  // hazard rocks that entered the path within reach, not avoided
  double distance_m = 0;
  double false_alarms_per_10m = 0;
};

// Scores an episode frame by frame. The frames need depth and instance ids
// (Renderer::Outputs::kGroundTruth); the first frame has no flow and scores nothing but its
// hazards.
class Scorecard {
 public:
  Scorecard(const Scenario& s, const ScoreParams& p = {});
  const FrameScore& add(const FrameView& v);
  ScoreSummary summary(double distance_m) const;
  const ScoreParams& params() const { return p_; }

 private:
  // The parts of add(), in order; each fills its part of frame_.
  void judge_hazards(const FrameView& v);
  void judge_triggers(const nav::Decision& d);
  void judge_tracks(const nav::Decision& d, const FlowTruth& truth, const cv::Mat& skyline);
  void judge_cluster_ttc(const FrameView& v);
  void judge_camera(const FrameView& v, const FlowTruth& truth, const cv::Mat& skyline);
  void remember(const FrameView& v);
  ScoreParams p_;
  RoverParams rover_;
  double hazard_m_, reach_m_, half_fov_;
  FrameScore frame_;
  bool have_prev_ = false;
  CameraImage prev_;  // depth and ids of the previous frame
  Eigen::Isometry3d prev_X_WC_ = Eigen::Isometry3d::Identity();
  double prev_t_ = 0;
  std::vector<cv::Point2f> prev_fresh_;  // corners detected in the previous frame
  cv::Mat rays_;
  bool prev_avoiding_ = false;
  FlowStats flow_, camera_;
  std::vector<double> foe_errors_, ttc_errors_;
  int fresh_ = 0, fresh_wrong_ = 0, triggers_ = 0, false_triggers_ = 0, alarms_ = 0,
      false_alarms_ = 0, missed_ = 0, skyline_ = 0, camera_skyline_ = 0;
  std::vector<int> in_path_;   // per rock id: frames it has been in the path within reach
  std::vector<bool> avoided_;  // per rock id: an avoidance frame while it was there
  std::vector<cv::Point2f> ref_from_, ref_to_;
  std::vector<float> ref_errors_;
};

}  // namespace roverloop::sim
