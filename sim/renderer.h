// The rover's virtual webcam: OpenGL 3.3 core through OSMesa (Mesa's llvmpipe) into an
// off-screen framebuffer — no display, no GPU. Draws the terrain, the rocks and the rover with a
// procedural regolith texture, the sun's light and shadows (baked once at start: the world is
// static) and dust haze, and reads back colour and, for ground truth, linear depth and instance
// ids. Camera frame: x right, y down, z forward (OpenCV's).
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "sim/camera_params.h"
#include "sim/world.h"

namespace roverloop::sim {

struct Intrinsics {
  double fx, fy, cx, cy;
  int width, height;
  double k1 = 0, k2 = 0;  // radial distortion (Brown), applied to normalised coordinates
  static Intrinsics from(const CameraParams& p);
  // Pixel of a point in the camera frame (z > 0), distortion included.
  Eigen::Vector2d project(const Eigen::Vector3d& pc) const;
  // Normalised undistorted ray (x/z, y/z) of each pixel, CV_32FC2 (inverts the distortion).
  cv::Mat rays() const;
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

  struct View {
    Eigen::Isometry3d X_WC;  // camera in world
    Eigen::Isometry3d X_WB;  // rover in world
  };
  // kColour fills rgb and gray only (depth_m and instances are left empty): the closed loop's
  // camera. kGroundTruth also draws and reads back depth and ids.
  enum class Outputs { kColour, kGroundTruth };
  // Renders the view from X_WC (camera in world) with the rover at X_WB, ground truth included.
  void render(const Eigen::Isometry3d& X_WC, const Eigen::Isometry3d& X_WB, CameraImage& out);
  // With motion blur: the shutter opens at `open` and closes at `close`; colour is the average of
  // the scene's motion_blur_subframes renders in between, depth and ids are those at `close`.
  void render(const View& open, const View& close, CameraImage& out, Outputs outputs);

  const std::string& gl_info() const { return info_; }  // vendor, renderer, version
  const Intrinsics& intrinsics() const { return K_; }
  struct Triangles {
    size_t terrain = 0, rocks = 0, rover = 0;
  };
  // Triangles drawn for the last frame (all sub-frames).
  const Triangles& last_triangles() const { return triangles_; }

 private:
  struct Gl;
  void bake_light(const World& world);
  // into the framebuffer, from the undistorted camera Kr_
  void draw_scene(const View& v);
  template <class T>
  void sensor(const T* colour, int channels, CameraImage& out);
  CameraParams p_;
  Intrinsics K_;   // the output camera
  Intrinsics Kr_;  // the rendered pinhole camera (wider than K_ when distortion is on)
  cv::Mat map_;    // output pixel -> rendered pixel (CV_32FC2) when distortion is on
  Triangles triangles_;

  std::unique_ptr<Gl> gl_;
  std::string info_;
  std::mt19937_64 noise_;
};

}  // namespace roverloop::sim
