#include "tools/frame_source.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <opencv2/imgcodecs.hpp>  // IMREAD_COLOR (the decoders are in the media module)
#include <opencv2/imgproc.hpp>

#include "config/fields.h"
#include "tools/media.h"

namespace roverloop {
namespace fs = std::filesystem;

namespace {

void to_gray(const cv::Mat& img, SourceFrame& out) {
  if (img.channels() == 1) {
    out.gray = img;
    cv::cvtColor(img, out.bgr, cv::COLOR_GRAY2BGR);
  } else {
    out.bgr = img;
    cv::cvtColor(img, out.gray, cv::COLOR_BGR2GRAY);
  }
}

bool is_image(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  for (const char* x : {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm", ".webp"})
    if (e == x) return true;
  return false;
}

// What keeps a file from cv::imread, or "" when nothing does. Only files that start as a PNG,
// JPEG, BMP, TIFF or PNM does, and do not carry DICOM's signature ("DICM" at byte 128), go to
// it: its DICOM decoder (GDCM) aborts the process on a malformed file instead of refusing it,
// and cv::imread asks it before the PNM decoder, so a file that starts as a PNM with "DICM" at
// byte 128 reached it too (two fuzzer findings).
std::string unreadable_signature(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  unsigned char h[132] = {};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  const std::streamsize n = in.gcount();
  auto is = [&](std::initializer_list<unsigned char> sig, size_t at = 0) {
    if (n < static_cast<std::streamsize>(at + sig.size())) return false;
    for (unsigned char c : sig)
      if (h[at++] != c) return false;
    return true;
  };
  if (is({'D', 'I', 'C', 'M'}, 128))
    return "it carries DICOM's signature, 'DICM' at byte 128, and replay reads no DICOM";
  const bool known = is({0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'}) || is({0xff, 0xd8, 0xff}) ||
                     is({'B', 'M'}) || is({'I', 'I', '*', 0}) || is({'M', 'M', 0, '*'}) ||
                     (n >= 2 && h[0] == 'P' && h[1] >= '1' && h[1] <= '6');
  return known ? "" : "its first bytes are not those of a PNG, JPEG, BMP, TIFF or PGM file";
}

class ImageListSource : public FrameSource {
 public:
  ImageListSource(std::vector<fs::path> files, double fps, std::string what)
      : files_(std::move(files)), fps_(fps), what_(std::move(what)) {
    // read the first one now, so a bad first file fails before any output is written
    cv::Mat first = read(0);
    size_ = first.size();
  }
  bool next(SourceFrame& out) override {
    if (i_ >= files_.size()) return false;
    cv::Mat img = read(i_);
    if (img.size() != size_)
      throw InputError(files_[i_].string() + ": image is " + std::to_string(img.cols) + "x" +
                       std::to_string(img.rows) + " but the sequence started at " +
                       std::to_string(size_.width) + "x" + std::to_string(size_.height) +
                       "; all images of a sequence must have one size");
    to_gray(img, out);
    out.t_s = static_cast<double>(i_) / fps_;
    out.name = files_[i_].filename().string();
    ++i_;
    return true;
  }
  std::string describe() const override {
    return what_ + " (" + std::to_string(files_.size()) + " images, " +
           std::to_string(size_.width) + "x" + std::to_string(size_.height) + ")";
  }
  cv::Size size() const override { return size_; }

 private:
  cv::Mat read(size_t i) const {
    const std::string problem = unreadable_signature(files_[i]);
    if (!problem.empty())
      throw InputError(files_[i].string() + ": cannot read this image (" + problem +
                       "); give PNG, JPEG, BMP, TIFF or PGM files");
    cv::Mat img = media::api().read(files_[i].string(), cv::IMREAD_COLOR);
    if (img.empty())
      throw InputError(files_[i].string() +
                       ": cannot read this image (missing, unreadable or not an image format "
                       "OpenCV knows); give PNG, JPEG, BMP, TIFF or PGM files");
    return img;
  }
  std::vector<fs::path> files_;
  double fps_;
  std::string what_;
  cv::Size size_;
  size_t i_ = 0;
};

class VideoSource : public FrameSource {
 public:
  VideoSource(const fs::path& file, double fps) : file_(file), cap_(media::api().video_decoder()) {
    if (!cap_->open(file.string()))
      throw InputError(file.string() +
                       ": cannot open this video (unknown container or codec); convert it, "
                       "e.g. `ffmpeg -i IN -c:v libx264 OUT.mp4`, or pass a folder of images");
    const double reported = cap_->fps();
    fps_ = reported > 0 && reported < 1000 ? reported : fps;  // a video's own timing wins
    if (!cap_->read(first_) || first_.empty())
      throw InputError(file.string() + ": the video has no readable frame");
    size_ = first_.size();
  }
  bool next(SourceFrame& out) override {
    cv::Mat img;
    if (!first_.empty()) {
      img = first_;
      first_.release();
    } else if (!cap_->read(img) || img.empty()) {
      return false;
    }
    to_gray(img, out);
    out.t_s = static_cast<double>(i_) / fps_;
    out.name = "video:" + std::to_string(i_);
    ++i_;
    return true;
  }
  std::string describe() const override {
    return file_.string() + " (video, " + std::to_string(size_.width) + "x" +
           std::to_string(size_.height) + " at " + std::to_string(fps_) + " fps)";
  }
  cv::Size size() const override { return size_; }

 private:
  fs::path file_;
  std::unique_ptr<media::VideoDecoder> cap_;
  cv::Mat first_;
  double fps_ = 0;
  cv::Size size_;
  size_t i_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_source(const std::vector<std::string>& inputs, double fps) {
  if (!(fps > 0))
    throw InputError("--fps must be greater than 0 (got " + config::number_text(fps, 6) + ")");
  if (inputs.empty())
    throw InputError("no input given: pass a video file, a folder of images or image files");
  for (const std::string& in : inputs)
    if (!fs::exists(in)) throw InputError(in + ": no such file or folder");
  if (inputs.size() == 1 && fs::is_directory(inputs[0])) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(inputs[0]))
      if (e.is_regular_file() && is_image(e.path())) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty())
      throw InputError(inputs[0] + ": the folder holds no images (.png .jpg .bmp .tif .pgm)");
    return std::make_unique<ImageListSource>(std::move(files), fps, inputs[0]);
  }
  if (inputs.size() == 1) {
    if (is_image(inputs[0]))
      throw InputError(
          inputs[0] +
          ": one image is not a sequence; give two or more images, a folder or a video");
    return std::make_unique<VideoSource>(inputs[0], fps);
  }
  std::vector<fs::path> files;
  for (const std::string& in : inputs) {
    if (fs::is_directory(in))
      throw InputError(in + ": a folder among several inputs; give one folder, or image files");
    files.emplace_back(in);
  }
  return std::make_unique<ImageListSource>(std::move(files), fps, "image list");
}

}  // namespace roverloop
