// The lens and sensor on the CPU, without GL: quantisation, grey conversion, gain, the noise's
// level-dependent sigma, seeding, and the point-spread function.
#include "sim/sensor_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace roverloop::sim {
namespace {

CameraParams small_camera() {
  CameraParams p;
  p.width_px = 64;
  p.height_px = 48;
  return p;
}

// A radiance image with every value 0..255 and fractions in between, four channels.
cv::Mat ramp(const CameraParams& p) {
  cv::Mat m(p.height_px, p.width_px, CV_32FC4);
  for (int v = 0; v < m.rows; ++v)
    for (int u = 0; u < m.cols; ++u) {
      const float x = static_cast<float>((v * m.cols + u) % 1021) * 0.25f;  // 0 .. 255
      m.at<cv::Vec4f>(v, u) = cv::Vec4f(x, 255.f - x, std::fmod(3.1f * x, 256.f), 1.f);
    }
  return m;
}

TEST(SensorModel, WithoutNoiseRoundsToEightBitsAndGreyIsBt601Luma) {
  CameraParams p = small_camera();
  p.read_noise_grey = 0;
  p.electrons_per_grey = 0;
  SensorModel sensor(p, 1);
  const cv::Mat in = ramp(p);
  CameraImage out;
  sensor.expose(in, out);
  ASSERT_EQ(out.rgb.type(), CV_8UC3);
  for (int v = 0; v < in.rows; ++v)
    for (int u = 0; u < in.cols; ++u)
      for (int k = 0; k < 3; ++k) {
        const float x = std::clamp(in.at<cv::Vec4f>(v, u)[k], 0.f, 255.f);
        const int want = static_cast<int>(std::floor(x + 0.5f));  // half up
        ASSERT_EQ(out.rgb.at<cv::Vec3b>(v, u)[k], want) << u << "," << v << " channel " << k;
      }
  // BT.601 luma: the weights of cv::COLOR_RGB2GRAY, whose vector code rounds a level apart
  // on some pixels
  cv::Mat grey;
  cv::cvtColor(out.rgb, grey, cv::COLOR_RGB2GRAY);
  EXPECT_LE(cv::norm(grey, out.gray, cv::NORM_INF), 1.0);
  for (int v = 0; v < in.rows; ++v)
    for (int u = 0; u < in.cols; ++u) {
      const cv::Vec3b c = out.rgb.at<cv::Vec3b>(v, u);
      const double y = 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2];  // 14-bit weights: +-0.01
      ASSERT_LE(std::abs(out.gray.at<uint8_t>(v, u) - y), 0.51) << u << "," << v;
    }
}

TEST(SensorModel, GainScalesTheRadianceAndClipsAtWhite) {
  CameraParams p = small_camera();
  p.read_noise_grey = 0;
  p.electrons_per_grey = 0;
  p.gain = 2.0;
  SensorModel sensor(p, 1);
  const cv::Mat in(p.height_px, p.width_px, CV_8UC4, cv::Scalar(10, 100, 200, 255));
  CameraImage out;
  sensor.expose(in, out);
  EXPECT_EQ(out.rgb.at<cv::Vec3b>(5, 5), cv::Vec3b(20, 200, 255));
}

TEST(SensorModel, NoiseHasTheReadAndShotSigmaOfItsLevel) {
  CameraParams p;  // the full frame: enough samples for the spread
  p.read_noise_grey = 2.0;
  p.electrons_per_grey = 20.0;
  SensorModel sensor(p, 7);
  const double want = std::sqrt(2.0 * 2.0 + 100.0 / 20.0);  // 3 grey levels at level 100
  EXPECT_NEAR(sensor.sigma(100), want, 1e-6);
  EXPECT_NEAR(sensor.sigma(0), 2.0, 1e-6);
  const cv::Mat in(p.height_px, p.width_px, CV_32FC4, cv::Scalar(100, 100, 100, 1));
  CameraImage out;
  sensor.expose(in, out);
  cv::Scalar mean, sd;
  cv::meanStdDev(out.rgb.reshape(1), mean, sd);
  EXPECT_NEAR(mean[0], 100.0, 0.05);
  // quantisation adds 1/12 of a level's square
  EXPECT_NEAR(sd[0], std::sqrt(want * want + 1.0 / 12), 0.03 * want);
}

TEST(SensorModel, TheSameSeedGivesTheSameFramesAndEachFrameNewNoise) {
  const CameraParams p = small_camera();
  const cv::Mat in = ramp(p);
  SensorModel a(p, 3), b(p, 3), c(p, 4);
  CameraImage a1, a2, b1, c1;
  a.expose(in, a1);
  a.expose(in, a2);
  b.expose(in, b1);
  c.expose(in, c1);
  EXPECT_EQ(cv::norm(a1.rgb, b1.rgb, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a1.rgb, a2.rgb, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a1.rgb, c1.rgb, cv::NORM_INF), 0.0);
}

TEST(SensorModel, TheLensSpreadsAPointAsAGaussianOfItsSigmaAndKeepsTheLight) {
  CameraParams p = small_camera();
  p.psf_sigma_px = 0;
  cv::Mat point(p.height_px, p.width_px, CV_32FC4, cv::Scalar::all(0));
  point.at<cv::Vec4f>(20, 30) = cv::Vec4f(200, 200, 200, 255);
  SensorModel sharp(p, 1);
  EXPECT_EQ(sharp.lens(point).data, point.data);  // no blur: the image itself
  p.psf_sigma_px = 1.0;
  SensorModel blurred(p, 1);
  const cv::Mat b = blurred.lens(point);
  ASSERT_EQ(b.type(), CV_32FC4);
  EXPECT_NEAR(cv::sum(b)[0], 200.0, 1e-3);
  const float centre = b.at<cv::Vec4f>(20, 30)[0];
  EXPECT_NEAR(b.at<cv::Vec4f>(20, 31)[0] / centre, std::exp(-0.5), 1e-4);
  EXPECT_NEAR(b.at<cv::Vec4f>(22, 30)[0] / centre, std::exp(-2.0), 1e-4);
  // the 8-bit render is blurred in 8 bits, rounded
  cv::Mat point8;
  point.convertTo(point8, CV_8UC4);
  const cv::Mat b8 = blurred.lens(point8);
  ASSERT_EQ(b8.type(), CV_8UC4);
  EXPECT_NEAR(b8.at<cv::Vec4b>(20, 31)[0], b.at<cv::Vec4f>(20, 31)[0], 1.0);
}

}  // namespace
}  // namespace roverloop::sim
