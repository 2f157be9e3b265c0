// An MP4 writer: H.264 where the FFmpeg behind OpenCV has an encoder for it, MPEG-4 part 2
// otherwise, MJPG in AVI as the last resort. Frames of any size; the first fixes it. The file is
// written as NAME.part.mp4 and renamed to NAME.mp4 by close(): a video that was never closed
// (an error on the way) is removed, and one cut by a kill is named as partial.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "tools/media.h"

namespace roverloop {

// NAME.part.EXT for NAME.EXT: where a video is written until it is closed.
std::string partial_name(const std::string& path);

class VideoWriter {
 public:
  VideoWriter(std::string path, double fps) : path_(std::move(path)), fps_(fps) {}
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  // Throws InputError when no codec can write the file.
  void write(const cv::Mat& bgr);
  void close();                                      // finishes the file and gives it its name
  const std::string& path() const { return path_; }  // may change to .avi on the fallback
  const std::string& codec() const { return codec_; }
  int frames() const { return frames_; }

 private:
  bool is_open() const { return w_ && w_->is_open(); }
  void release();  // ends the encoder's stream (with the heap fill, as write())
  std::string path_;
  std::string part_;  // the file being written
  double fps_;
  std::unique_ptr<media::VideoEncoder> w_;  // made by the first write
  std::string codec_;
  int frames_ = 0;
};

}  // namespace roverloop
