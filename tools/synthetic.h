// Synthetic image sequences with known motion, made from seeded procedural textures: the
// built-in input of `roverloop replay --synthetic` and the ground truth of the nav tests.
//
// A scene is a pinhole camera translating at constant velocity in front of textured planes
// parallel to the image (a far background and optional near "obstacle" patches), so the true
// FOE and every plane's TTC are known in closed form:
//   FOE = c + f (Tx, Ty) / Tz,   TTC of a plane at depth Z = (Z - z_cam) / Tz frames.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace roverloop::synth {

// A seeded multi-octave value-noise texture with pebble-like blobs, 8-bit grey.
cv::Mat texture(cv::Size size, uint64_t seed);

struct Plane {
  double z_m = 10.0;    // depth at frame 0
  cv::Rect2d extent_m;  // world X (right), Y (down) extent; empty = the whole view
  double texture_px_per_m = 200.0;
  uint64_t seed = 1;
  double contrast = 1.0;  // texture contrast about mid-grey, 0..1
};

struct Scene {
  cv::Size size{352, 280};
  double f_px = 377.0;
  cv::Point2d c{175.5, 139.5};
  cv::Point3d velocity_m_per_frame{0.0, 0.0, 0.05};
  double fps = 7.0;
  std::vector<Plane> planes;  // drawn in order: the first is the background
};

class SceneRenderer {
 public:
  explicit SceneRenderer(const Scene& scene);
  cv::Mat render(int frame) const;  // 8-bit grey
  cv::Point2d true_foe() const;
  double ttc_frames(int plane, int frame) const;
  double ttc_s(int plane, int frame) const { return ttc_frames(plane, frame) / scene_.fps; }
  const Scene& scene() const { return scene_; }

 private:
  Scene scene_;
  std::vector<cv::Mat> textures_;
};

// The built-in replay sequence: the rover drives at 0.3 m/s (7 fps) towards a rock on the left
// of its path, in front of a far textured slope.
Scene rock_on_left_scene(int side = -1);

// A pure image translation of a texture by (dx, dy) pixels per frame.
cv::Mat translated(const cv::Mat& texture, cv::Size size, cv::Point2d shift);

}  // namespace roverloop::synth
