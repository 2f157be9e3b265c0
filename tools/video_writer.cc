#include "tools/video_writer.h"

#include <malloc.h>

#include <cstdio>
#include <filesystem>

#include "tools/input_error.h"

namespace roverloop {

std::string partial_name(const std::string& path) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + ".part" + p.extension().string())).string();
}

namespace {

// The H.264 path of FFmpeg and x264 reads heap memory it has not written (the stream depends on
// what an earlier allocation left there; MPEG-4 part 2 does not), so two identical recordings
// gave two different video.mp4 files. While the encoder runs, glibc fills each new allocation
// with one fixed byte (M_PERTURB), which makes the stream a function of the frames alone.
// The fill stops when the encoder returns: the simulator's own allocations are not slowed.
constexpr int kEncoderHeapFill = 0x5a;

class FilledHeap {
 public:
  FilledHeap() { mallopt(M_PERTURB, kEncoderHeapFill); }
  ~FilledHeap() { mallopt(M_PERTURB, 0); }
  FilledHeap(const FilledHeap&) = delete;
  FilledHeap& operator=(const FilledHeap&) = delete;
};

}  // namespace

void VideoWriter::write(const cv::Mat& bgr) {
  const FilledHeap filled;
  if (!is_open()) {
    if (!w_) w_ = media::api().video_encoder();
    struct Try {
      const char fourcc[5];
      const char* name;
      const char* ext;
    };
    for (const Try& t : {Try{"avc1", "h264", ".mp4"}, Try{"mp4v", "mpeg4", ".mp4"},
                         Try{"MJPG", "mjpeg", ".avi"}}) {
      std::string path = path_;
      if (std::string(t.ext) == ".avi" && path.size() > 4)
        path = path.substr(0, path.size() - 4) + t.ext;
      const std::string part = partial_name(path);
      if (w_->open(part, t.fourcc, fps_, bgr.size())) {
        codec_ = t.name;
        path_ = path;
        part_ = part;
        break;
      }
    }
    if (!is_open()) throw InputError(path_ + ": cannot open a video writer (no codec)");
  }
  w_->write(bgr);
  ++frames_;
}

void VideoWriter::release() {
  const FilledHeap filled;
  w_->release();
}

void VideoWriter::close() {
  if (!is_open()) return;
  release();
  std::error_code ec;
  std::filesystem::rename(part_, path_, ec);
  if (ec) throw InputError(path_ + ": cannot finish the video (" + ec.message() + ")");
}

VideoWriter::~VideoWriter() {
  if (!is_open()) return;
  release();
  std::remove(part_.c_str());
}

}  // namespace roverloop
