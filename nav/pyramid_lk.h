// Pyramidal Lucas–Kanade feature tracking (Bouguet's formulation, the paper's ref. [7]).
//
// Own implementation instead of cv::calcOpticalFlowPyrLK so that a tracker owns every buffer
// it uses (after the first frame of a size, tracking allocates nothing) and its results are
// bit-identical for the same input on the same build. Images are float grey levels 0..255.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "config/fields.h"

namespace roverloop::nav {

struct LkParams {
  int window_px = 13;        // side of the tracking window (odd)
  int max_level = 3;         // pyramid levels above the full image (OpenCV's maxLevel)
  int max_iterations = 20;   // Gauss–Newton iterations per level at most
  double epsilon_px = 0.01;  // stop iterating when the update is smaller than this
  double min_eigen = 0.05;   // lost when the window's mean gradient covariance has a smaller
                             // eigenvalue than this, (grey/px)^2: a window without texture
  double max_error = 20.0;   // lost when the mean absolute residual exceeds this, grey levels
  double max_fb_px = 0.0;    // extension: the navigator tracks each vector back, and drops it
                             // when it returns farther than this from its start (0 = off, as
                             // in the paper): a window that slid off its corner does not return
};

template <class V>
void visit_fields(LkParams& p, V& v) {
  v.field({"window_px", 3, 41, "px", "side of the LK window, odd"}, p.window_px);
  v.field({"max_level", 0, 6, "", "pyramid levels above the full image"}, p.max_level);
  v.field({"max_iterations", 1, 100, "", "iterations per level at most"}, p.max_iterations);
  v.field({"epsilon_px", 1e-5, 1, "px", "convergence threshold on the update"}, p.epsilon_px);
  v.field({"min_eigen", 0, 1e6, "(grey/px)^2", "minimum texture in the window"}, p.min_eigen);
  v.field({"max_error", 0, 255, "grey", "maximum mean absolute residual of a tracked window"},
          p.max_error);
  v.field({"max_fb_px", 0, 100, "px", "forward-backward error that drops a track (0 = off)"},
          p.max_fb_px);
}

// Throws std::invalid_argument naming the field when a value is out of range or window_px is
// even. check_rules: the even window only (for a caller that has checked the ranges).
void check(const LkParams& p, const std::string& prefix = "lk");
void check_rules(const LkParams& p, const std::string& prefix);

// An image pyramid with Scharr gradients at every level. Every level is stored transposed, a
// row per image column (the tracker reads window columns as contiguous runs), with a mirrored
// border of kPad pixels, so windows near the edge need no special case: pixel (x, y) of a level
// is element (row x + kPad, column y + kPad) of its images. build() reuses its buffers.
class Pyramid {
 public:
  static constexpr int kPad = 24;  // > half of the largest window (41 px)

  void build(const cv::Mat& gray8, int max_level);
  int levels() const { return static_cast<int>(img_.size()); }
  const cv::Mat& image(int level) const { return img_[level]; }  // padded, transposed, float grey
  const cv::Mat& grad_x(int level) const { return gx_[level]; }
  const cv::Mat& grad_y(int level) const { return gy_[level]; }
  cv::Size size(int level) const { return size_[level]; }  // without the padding
  bool empty() const { return img_.empty(); }

 private:
  std::vector<cv::Mat> img_, gx_, gy_;  // views of the stores without their last row
  // the images with one more row, of zeros: the tracker reads up to a few elements past a
  // window column, which runs past the end of the last row for a window at the bottom right
  std::vector<cv::Mat> img_store_, gx_store_, gy_store_;
  std::vector<cv::Size> size_;
  std::vector<cv::Mat> tmp_;  // per level, so that no buffer changes size
  cv::Mat gray_t_;            // the input, transposed
};

enum class TrackStatus : unsigned char { kOk = 0, kOutOfImage, kNoTexture, kHighError };
const char* to_string(TrackStatus s);

class PyramidLk {
 public:
  // The parameters must pass check(params) (the navigator checks all of its parameters once).
  explicit PyramidLk(const LkParams& params);

  // Tracks `from` (positions in `prev`, full-resolution pixels) into `cur`. `to` receives the
  // new positions; when `use_guess` it holds initial guesses on entry. `error` is the mean
  // absolute residual in grey levels.
  void track(const Pyramid& prev, const Pyramid& cur, const std::vector<cv::Point2f>& from,
             std::vector<cv::Point2f>& to, std::vector<TrackStatus>& status,
             std::vector<float>& error, bool use_guess = false);

  const LkParams& params() const { return p_; }

  // four floats, four rows of a window column, each computed as a scalar would be
  using Lanes = float __attribute__((vector_size(16)));

 private:
  LkParams p_;
  std::vector<Lanes> t_, tx_, ty_;  // template window and its gradients, by column
};

}  // namespace roverloop::nav
