// OpenCV's image decoders, its encoders of formats other than PNG, and its video I/O, in a module
// (libroverloop_media.so) loaded the first time a command needs one. Linked into every process,
// imgcodecs and videoio bring about 210 shared libraries (GDAL, GDCM, FFmpeg, GStreamer ...)
// whose loading and relocation cost each start about 0.2 s: `--help`, a bad-input error, an
// exec'd episode. A command that only renders, steers and writes PNGs never loads them.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace roverloop::media {

// cv::VideoWriter through FFmpeg.
class VideoEncoder {
 public:
  virtual ~VideoEncoder() = default;
  // cv::VideoWriter::open(path, cv::CAP_FFMPEG, fourcc, fps, size, colour).
  virtual bool open(const std::string& path, const char (&fourcc)[5], double fps,
                    cv::Size size) = 0;
  virtual bool is_open() const = 0;
  virtual void write(const cv::Mat& bgr) = 0;
  virtual void release() = 0;
};

// cv::VideoCapture through FFmpeg.
class VideoDecoder {
 public:
  virtual ~VideoDecoder() = default;
  virtual bool open(const std::string& path) = 0;
  virtual double fps() const = 0;  // as the container reports it (0 when it does not)
  virtual bool read(cv::Mat& bgr) = 0;
};

// What the module exports, by the C name "roverloop_media_api".
struct Api {
  int version;  // kApiVersion of the module's build
  // cv::imencode(ext, image, out, params); false when no encoder takes the image.
  bool (*encode)(const std::string& ext, const cv::Mat& image, std::vector<unsigned char>& out,
                 const std::vector<int>& params);
  // cv::imread(path, flags); empty when it cannot be read.
  cv::Mat (*read)(const std::string& path, int flags);
  std::unique_ptr<VideoEncoder> (*video_encoder)();
  std::unique_ptr<VideoDecoder> (*video_decoder)();
};
constexpr int kApiVersion = 1;

// The module's functions, loaded on the first call (thread-safe). Throws std::runtime_error
// naming the module's path and the loader's reason when it cannot be loaded.
const Api& api();

// Loads the module now: a batch that forks its episodes calls it first, so that they inherit
// it instead of each loading it again.
void preload();

}  // namespace roverloop::media
