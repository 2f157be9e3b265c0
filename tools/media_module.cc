// The media module: OpenCV's imgcodecs and videoio behind the interface of tools/media.h.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "tools/media.h"

namespace roverloop::media {

namespace {

class Encoder final : public VideoEncoder {
 public:
  bool open(const std::string& path, const char (&fourcc)[5], double fps, cv::Size size) override {
    return w_.open(path, cv::CAP_FFMPEG,
                   cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]), fps, size,
                   true);
  }
  bool is_open() const override { return w_.isOpened(); }
  void write(const cv::Mat& bgr) override { w_.write(bgr); }
  void release() override { w_.release(); }

 private:
  cv::VideoWriter w_;
};

class Decoder final : public VideoDecoder {
 public:
  bool open(const std::string& path) override {
    return cap_.open(path, cv::CAP_FFMPEG) && cap_.isOpened();
  }
  double fps() const override { return cap_.get(cv::CAP_PROP_FPS); }
  bool read(cv::Mat& bgr) override { return cap_.read(bgr); }

 private:
  cv::VideoCapture cap_;
};

bool encode(const std::string& ext, const cv::Mat& image, std::vector<unsigned char>& out,
            const std::vector<int>& params) {
  return cv::imencode(ext, image, out, params);
}

cv::Mat read(const std::string& path, int flags) { return cv::imread(path, flags); }

std::unique_ptr<VideoEncoder> video_encoder() { return std::make_unique<Encoder>(); }
std::unique_ptr<VideoDecoder> video_decoder() { return std::make_unique<Decoder>(); }

constexpr Api kApi{kApiVersion, encode, read, video_encoder, video_decoder};

}  // namespace

}  // namespace roverloop::media

extern "C" __attribute__((visibility("default"))) const roverloop::media::Api*
roverloop_media_api() {
  return &roverloop::media::kApi;
}
