// The PNG encoder: OpenCV's decoder reads back every pixel, and the bytes are those of
// cv::imencode with the same level, so that files do not change with the encoder.
#include "tools/png_encoder.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace roverloop {
namespace {

TEST(PngEncoder, GivesOpenCVsBytesAndEveryPixelBack) {
  cv::RNG rng(7);
  for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3, CV_16UC4}) {
    cv::Mat m(37, 53, type);
    rng.fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_8U ? 256 : 65536);
    cv::GaussianBlur(m, m, {5, 5}, 1.5);  // something for zlib to pack
    for (int level : {kPngFast, 0, 1, 3, 9}) {
      SCOPED_TRACE("type " + std::to_string(type) + " level " + std::to_string(level));
      std::vector<unsigned char> ours, opencv;
      ASSERT_TRUE(encode_png(m, level, ours));
      std::vector<int> params;
      if (level != kPngFast) params = {cv::IMWRITE_PNG_COMPRESSION, level};
      ASSERT_TRUE(cv::imencode(".png", m, opencv, params));
      EXPECT_EQ(ours, opencv);
      const cv::Mat back = cv::imdecode(ours, cv::IMREAD_UNCHANGED);
      ASSERT_EQ(back.type(), m.type());
      EXPECT_EQ(cv::norm(back, m, cv::NORM_INF), 0);
    }
  }
}

TEST(PngEncoder, RefusesWhatPngCannotHold) {
  std::vector<unsigned char> out{1, 2, 3};
  EXPECT_FALSE(encode_png(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0.5)), 1, out));
  EXPECT_TRUE(out.empty());
  EXPECT_FALSE(encode_png(cv::Mat(4, 4, CV_8UC2, cv::Scalar(1, 2)), 1, out));
  EXPECT_FALSE(encode_png(cv::Mat(), 1, out));
  // a level out of zlib's range is clamped, not refused
  EXPECT_TRUE(encode_png(cv::Mat(4, 4, CV_8UC1, cv::Scalar(9)), 42, out));
  EXPECT_EQ(cv::imdecode(out, cv::IMREAD_UNCHANGED).at<unsigned char>(3, 3), 9);
}

}  // namespace
}  // namespace roverloop
