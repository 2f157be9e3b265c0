// The rover's virtual webcam: OpenGL 3.3 core through OSMesa (Mesa's llvmpipe) into an
// off-screen framebuffer — no display, no GPU. Draws the terrain, the rocks and the rover with a
// procedural regolith texture, Lambert sun light and dust haze, and reads back colour, linear
// depth and instance ids. Camera frame: x right, y down, z forward (OpenCV's).
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <random>
#include <string>

#include "sim/camera_params.h"
#include "sim/world.h"

namespace roverloop::sim {

struct Intrinsics {
  double fx, fy, cx, cy;
  int width, height;
  static Intrinsics from(const CameraParams& p);
};

struct CameraImage {
  cv::Mat rgb;        // CV_8UC3 (RGB order), with sensor noise
  cv::Mat gray;       // CV_8UC1, what the navigator gets
  cv::Mat depth_m;    // CV_32F, distance along the optical axis; 0 where nothing (sky)
  cv::Mat instances;  // CV_16U: terrain 0, rocks 1..n, rover kRoverId, sky kSkyId
};

constexpr uint16_t kRoverId = 60000;
constexpr uint16_t kSkyId = 65535;

// The camera mount: camera frame in the chassis frame.
Eigen::Isometry3d camera_in_body(const CameraParams& p);

class Renderer {
 public:
  // Creates the OSMesa context and uploads the world's meshes. Throws std::runtime_error with a
  // clear message when OSMesa or a 3.3 core context is not available.
  Renderer(const CameraParams& p, const World& world, uint64_t seed);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders the view from X_WC (camera in world) with the rover at X_WB.
  void render(const Eigen::Isometry3d& X_WC, const Eigen::Isometry3d& X_WB, CameraImage& out);

  const std::string& gl_info() const { return info_; }  // vendor, renderer, version
  const Intrinsics& intrinsics() const { return K_; }

 private:
  struct Gl;
  CameraParams p_;
  Intrinsics K_;
  std::unique_ptr<Gl> gl_;
  std::string info_;
  std::mt19937_64 noise_;
};

}  // namespace roverloop::sim
