// An MP4 writer: H.264 where the FFmpeg behind OpenCV has an encoder for it, MPEG-4 part 2
// otherwise, MJPG in AVI as the last resort. Frames of any size; the first fixes it.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

namespace roverloop {

class VideoWriter {
 public:
  VideoWriter(std::string path, double fps) : path_(std::move(path)), fps_(fps) {}
  // Throws InputError when no codec can write the file.
  void write(const cv::Mat& bgr);
  void close();
  const std::string& path() const { return path_; }  // may change to .avi on the fallback
  const std::string& codec() const { return codec_; }
  int frames() const { return frames_; }

 private:
  std::string path_;
  double fps_;
  cv::VideoWriter w_;
  std::string codec_;
  int frames_ = 0;
};

}  // namespace roverloop
