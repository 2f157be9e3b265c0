// Writes a camera sequence with its ground truth in the formats the field reads: PNG frames,
// 16-bit depth (mm) and instance ids, Middlebury .flo flow with a validity mask, TUM poses,
// OpenCV FileStorage intrinsics, the true FOE and rock TTCs per frame, and a contact sheet.
// Used by `roverloop render` and `roverloop record`.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim/ground_truth.h"
#include "sim/renderer.h"
#include "tools/output_file.h"
#include "tools/video_writer.h"

namespace roverloop {

struct SequenceOptions {
  std::string rgb_dir = "rgb";  // `render` writes rgb/, `record` frames/
  bool gray = true;             // gray/ (what the navigator reads)
  bool video = false;           // video.mp4
  bool npy_depth = false;       // depth_npy/*.npy (float32 metres) besides the PNGs
  double fps = 7.0;
  int expected_frames = 0;  // spreads the contact sheet's 4 rows over them (0: the first 4)
};

class SequenceWriter {
 public:
  // Creates the folders; throws InputError when `dir` cannot be written.
  SequenceWriter(std::string dir, const sim::Intrinsics& K, SequenceOptions o);

  // Frame `index` at time t: images, pose, and (from the second frame) the flow from the previous
  // frame, the true FOE and the true TTC of each visible rock (median over its pixels).
  void add(double t_s, const sim::CameraImage& img, const Eigen::Isometry3d& X_WC);
  // Writes camera.yaml and contact_sheet.png, closes the video and puts poses.txt and
  // foe_ttc.csv in place; returns the number of frames. Throws InputError naming a file that
  // could not be written.
  int finish();

  const std::string& dir() const { return dir_; }

 private:
  std::string path(const std::string& sub, int index, const char* ext) const;
  std::string dir_;
  sim::Intrinsics K_;
  SequenceOptions o_;
  cv::Mat rays_;
  std::unique_ptr<OutputFile> poses_, foe_ttc_;
  std::unique_ptr<VideoWriter> video_;
  int index_ = 0;
  sim::CameraImage prev_;
  Eigen::Isometry3d prev_X_WC_ = Eigen::Isometry3d::Identity();
  double prev_t_ = 0;
  std::vector<cv::Mat> sheet_;  // rows: RGB | depth | instances | flow
};

cv::Mat colourise_depth(const cv::Mat& depth_m);  // turbo, 0..20 m, black = none
cv::Mat colourise_ids(const cv::Mat& ids);        // a colour per id, terrain grey, sky black

}  // namespace roverloop
