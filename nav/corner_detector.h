// Shi–Tomasi corners (the paper's eq. 1–2): the smaller eigenvalue of the gradient covariance
// over a window, kept where it exceeds a noise threshold and a fraction of the strongest
// response, is a local maximum, and lies at least a minimum distance from stronger corners.
//
// Written by hand rather than with cv::goodFeaturesToTrack: one pass builds the eigenvalue map
// with running box sums (OpenCV's box filter is two thirds of its cornerMinEigenVal), and every
// buffer is owned by the detector, so after the first frame of a size a call allocates nothing.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "config/fields.h"

namespace roverloop::nav {

struct CornerParams {
  int max_corners = 150;          // the paper's value
  double quality_level = 0.05;    // fraction of the strongest response; paper: 5–10 %
  double noise_threshold = 5e-4;  // absolute floor on the min eigenvalue, in (grey/255 per px)^2
                                  // summed over the window; above read noise of ~2 grey levels
  int window_px = 3;              // side of the covariance window (odd)
  double min_distance_px = 6.0;   // corners closer than this to a stronger one are dropped
  int border_px = 8;              // no corners this close to the image edge (LK needs room)
};

template <class V>
void visit_fields(CornerParams& p, V& v) {
  v.field({"max_corners", 1, 5000, "", "most corners kept per detection (paper: 150)"},
          p.max_corners);
  v.field({"quality_level", 0.001, 1, "",
           "fraction of the strongest min-eigenvalue (paper: 0.05-0.10)"},
          p.quality_level);
  v.field({"noise_threshold", 0, 1, "(grey/255/px)^2", "absolute floor on the min eigenvalue"},
          p.noise_threshold);
  v.field({"window_px", 3, 15, "px", "side of the covariance window, odd"}, p.window_px);
  v.field({"min_distance_px", 0, 100, "px", "minimum spacing between corners"}, p.min_distance_px);
  v.field({"border_px", 1, 64, "px", "margin kept free of corners"}, p.border_px);
}

// Throws std::invalid_argument naming the field when a value is out of range or window_px is
// even. check_rules: the even window only (for a caller that has checked the ranges).
void check(const CornerParams& p, const std::string& prefix = "corners");
void check_rules(const CornerParams& p, const std::string& prefix);

struct CornerResult {
  std::vector<cv::Point2f> corners;  // strongest first
  std::vector<float> strength;       // min eigenvalue of each corner
  float max_response = 0.f;          // strongest min eigenvalue in the frame
  float threshold = 0.f;             // the acceptance threshold that was applied
};

class CornerDetector {
 public:
  // The parameters must pass check(params) (the navigator checks all of its parameters once).
  explicit CornerDetector(const CornerParams& params);

  // Detects corners in an 8-bit grayscale image. Corners closer than min_distance_px to any
  // point of `keep_away` are not returned (used to top up a set of tracked features), and at
  // most `max_new` (default: max_corners) are returned.
  void detect(const cv::Mat& gray, CornerResult& out,
              const std::vector<cv::Point2f>& keep_away = {}, int max_new = -1);

  // Sizes the result for max_new corners (the candidate list is sized on the first frame).
  void reserve(size_t max_new, CornerResult& out);

  const CornerParams& params() const { return p_; }
  // The last min-eigenvalue map (CV_32F, same size as the input; zero at the borders).
  const cv::Mat& response() const { return eig_; }

 private:
  void eigen_map(const cv::Mat& gray);
  void gradient_products(const cv::Mat& gray);  // ixx_, ixy_, iyy_
  void min_eigenvalues(int w, int h);           // eig_ from them

  CornerParams p_;
  cv::Mat ixx_, ixy_, iyy_;                            // gradient products (CV_32F)
  cv::Mat eig_;                                        // min eigenvalue map (CV_32F)
  std::vector<float> eig_lanes_;                       // four of its rows, interleaved
  std::vector<float> col_xx_, col_xy_, col_yy_;        // running column sums
  std::vector<float> rows_xx_, rows_xy_, rows_yy_;     // those of four rows, a row after another
  std::vector<float> lanes_xx_, lanes_xy_, lanes_yy_;  // the same, interleaved
  struct Candidate {
    float value;
    int index;
  };
  std::vector<Candidate> candidates_;
  // min-distance grid: each cell of side min_distance holds at most 4 accepted points
  std::vector<int> grid_count_;
  std::vector<cv::Point2f> grid_points_;
};

}  // namespace roverloop::nav
