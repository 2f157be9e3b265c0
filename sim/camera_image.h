// What the camera delivers each frame: the noisy colour and grey images, and for ground truth the
// depth and instance id of every pixel.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

namespace roverloop::sim {

struct CameraImage {
  cv::Mat rgb;        // CV_8UC3 (RGB order), with sensor noise
  cv::Mat gray;       // CV_8UC1, what the navigator gets
  cv::Mat depth_m;    // CV_32F, distance along the optical axis; 0 where nothing (sky)
  cv::Mat instances;  // CV_16U: terrain 0, rocks 1..n, rover kRoverId, sky kSkyId
};

constexpr uint16_t kRoverId = 60000;
constexpr uint16_t kSkyId = 65535;

}  // namespace roverloop::sim
