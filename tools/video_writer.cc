#include "tools/video_writer.h"

#include "tools/input_error.h"

namespace roverloop {

void VideoWriter::write(const cv::Mat& bgr) {
  if (!w_.isOpened()) {
    struct Try {
      const char* fourcc;
      const char* name;
      const char* ext;
    };
    for (const Try& t : {Try{"avc1", "h264", ".mp4"}, Try{"mp4v", "mpeg4", ".mp4"},
                         Try{"MJPG", "mjpeg", ".avi"}}) {
      std::string path = path_;
      if (std::string(t.ext) == ".avi" && path.size() > 4)
        path = path.substr(0, path.size() - 4) + t.ext;
      if (w_.open(path, cv::CAP_FFMPEG,
                  cv::VideoWriter::fourcc(t.fourcc[0], t.fourcc[1], t.fourcc[2], t.fourcc[3]), fps_,
                  bgr.size(), true)) {
        codec_ = t.name;
        path_ = path;
        break;
      }
    }
    if (!w_.isOpened()) throw InputError(path_ + ": cannot open a video writer (no codec)");
  }
  w_.write(bgr);
  ++frames_;
}

void VideoWriter::close() { w_.release(); }

}  // namespace roverloop
