// The camera between the scene's radiance and the 8-bit frame, on the CPU: the lens blur (a
// Gaussian point-spread function), then the sensor's gain, shot and read noise and quantisation,
// and the grey frame the navigator gets. Needs no GL: the renderer hands it the radiance image.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "sim/camera_image.h"
#include "sim/camera_params.h"

namespace roverloop::sim {

class SensorModel {
 public:
  // The noise stream is seeded from `seed`: a table of standard normal draws now, one key per
  // frame after that, so that the same seed gives the same frames.
  SensorModel(const CameraParams& p, uint64_t seed);

  // The lens: `colour` (CV_8UC4 or CV_32FC4) blurred by a Gaussian of psf_sigma_px, in its own
  // type (a view of a buffer reused by the next call); `colour` itself when psf_sigma_px is 0.
  cv::Mat lens(const cv::Mat& colour);

  // The sensor: `colour` (width_px x height_px, CV_8U or CV_32F, 3 or 4 channels, RGB first, in
  // grey levels) times the gain, plus shot noise (Poisson, as a Gaussian of variance signal /
  // electrons_per_grey) and read noise, one draw per channel, quantised to 8 bits into out.rgb;
  // then out.gray as ITU-R BT.601 luma. Draws the next frame's noise.
  void expose(const cv::Mat& colour, CameraImage& out);

  // Noise sigma (grey) at a signal level 0..255.
  float sigma(int level) const { return sigma_of_level_[static_cast<size_t>(level)]; }

 private:
  template <class T>
  void expose(const T* colour, int channels, CameraImage& out);
  CameraParams p_;
  std::mt19937_64 noise_;
  std::vector<float> normal_table_;    // 4096 standard normal draws (16 KB: in the L1 cache)
  std::vector<float> sigma_of_level_;  // noise sigma (grey) by signal level 0..255
  // an 8-bit input's exposed level (times the gain) and its noise sigma, by input value 0..255:
  // the values the per-pixel arithmetic of a float input gives
  std::vector<float> exposed_of_input_, sigma_of_input_;
  cv::Mat blurred_;  // colour after the lens blur
};

}  // namespace roverloop::sim
