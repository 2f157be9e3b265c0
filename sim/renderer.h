// The rover's virtual webcam: OpenGL 3.3 core through OSMesa (Mesa's llvmpipe) into an
// off-screen framebuffer — no display, no GPU. Draws the terrain, the rocks and the rover with a
// procedural regolith texture, the sun's light and shadows (baked once at start: the world is
// static) and dust haze, and reads back colour and, for ground truth, linear depth and instance
// ids. Camera frame: x right, y down, z forward (OpenCV's).
//
// Its parts: the camera's geometry (sim/camera_model.h), the GL passes (sim/render/), the lens
// and sensor on the CPU (sim/sensor_model.h). The renderer owns the frame: motion blur over the
// exposure, radial distortion, then the sensor.
#pragma once

#include <Eigen/Geometry>
#include <deque>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "sim/camera_image.h"
#include "sim/camera_model.h"
#include "sim/camera_params.h"
#include "sim/sensor_model.h"
#include "sim/world.h"

namespace roverloop::sim {

class Renderer {
 public:
  // Creates the OSMesa context and uploads the world's meshes. Throws std::runtime_error with a
  // clear message when OSMesa or a 3.3 core context is not available. The world's physics rate
  // turns exposure_ms into physics ticks for motion blur.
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

  // The closed loop's camera, which keeps the rover's recent poses for motion blur itself:
  // advance() after every physics tick with the rover's pose, capture() on the camera's ticks. The
  // shutter closes at X_WB (the camera on its mount) and opens at the oldest pose kept, the
  // last exposure_ms of ticks (at the first frame: X_WB too).
  void advance(const Eigen::Isometry3d& X_WB);
  void capture(const Eigen::Isometry3d& X_WB, CameraImage& out, Outputs outputs);

  // A folder where the renderers this process creates afterwards keep the sun's baked light, one
  // entry per world and sun (the newest 16): a renderer of a world baked before loads its light
  // instead, the same bit for bit (sim/render/bake_cache.h). Empty (the default): no cache.
  static void use_bake_cache(std::filesystem::path dir);
  // Whether this renderer loaded its light from the bake cache.
  bool light_cached() const;

  // Makes a GL context for p's frame size, compiles the renderer's programs and draws a small
  // scene with them (llvmpipe compiles a program's variants at its first draw), and keeps it all
  // for the next renderer of this process with that frame size (as a renderer that ends keeps its
  // own, freed of its scene, when none is kept). A batch that forks its episodes
  // calls it first: each fork then starts with a context and its programs compiled (a renderer
  // that makes its own spends about 0.1 s on it, with Mesa's shader cache). Only with
  // LP_NUM_THREADS=0 in a single-threaded process (a fork of a process with threads may only
  // exec); false when it made nothing or when the process has a thread more after it.
  static bool prepare(const CameraParams& p);
  // Whether a context, prepared or left by a renderer, waits for the next renderer.
  static bool prepared() { return prepared_gl() != nullptr; }

  const std::string& gl_info() const { return info_; }  // vendor, renderer, version
  const Intrinsics& intrinsics() const { return K_; }
  struct Triangles {
    size_t terrain = 0, rocks = 0, rover = 0;
  };
  // Triangles drawn for the last frame (all sub-frames).
  const Triangles& last_triangles() const { return triangles_; }
  // Wall time of the last frame's stages (all sub-frames), microseconds, measured only after
  // set_timed(true): the renderer then waits for the GL (glFinish) after each pass, which costs
  // a little, so the closed loop does not time them.
  struct StageTimes {
    double geometry_us = 0, shade_us = 0, readback_us = 0, lens_us = 0, sensor_us = 0;
  };
  void set_timed(bool on) { timed_ = on; }
  const StageTimes& last_times() const { return times_; }

 private:
  struct Gl;
  static std::unique_ptr<Gl>& prepared_gl();  // prepare()'s, until a renderer takes it
  static std::unique_ptr<Gl> make_gl(int width, int height);
  void read_ground_truth(CameraImage& out) const;
  CameraParams p_;
  Intrinsics K_;      // the output camera
  PinholeView view_;  // the rendered pinhole camera (wider than K_ when distortion is on) and the
                      // map from K_'s pixels into it
  Eigen::Isometry3d X_BC_;
  Triangles triangles_;
  bool timed_ = false;
  StageTimes times_;
  std::unique_ptr<Gl> gl_;
  std::string info_;
  SensorModel sensor_;
  std::deque<View> recent_;  // poses after the last physics ticks, for motion blur
  size_t blur_ticks_;        // how many are kept: the exposure in ticks, at least 1
};

}  // namespace roverloop::sim
