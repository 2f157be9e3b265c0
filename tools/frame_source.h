// Frames for the navigator from a video file, a folder of images (sorted by name) or a list
// of image files. Every problem is reported as an InputError naming the file and the fix.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "tools/input_error.h"

namespace roverloop {

struct SourceFrame {
  cv::Mat bgr;   // as read (grey inputs are expanded to BGR)
  cv::Mat gray;  // CV_8UC1, what the navigator gets
  double t_s = 0.0;
  std::string name;  // file name, or "video:<index>"
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // false at the end of the input
  virtual bool next(SourceFrame& out) = 0;
  virtual std::string describe() const = 0;
  virtual cv::Size size() const = 0;
};

// `inputs`: one video file, one folder, or two or more image files. `fps` gives the timing of
// images (and of a video that reports none); must be > 0.
std::unique_ptr<FrameSource> open_source(const std::vector<std::string>& inputs, double fps);

}  // namespace roverloop
