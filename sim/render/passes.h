// The camera view is drawn in two passes. llvmpipe shades in 4x4-pixel blocks, so the many
// small terrain triangles would each pay for whole blocks of the costly regolith shader:
// 1. geometry: terrain, rocks and the rover with a cheap shader into a surface texture of two
//    floats per pixel: the depth along the optical axis, and the instance id with the rocks'
//    baked light as its fraction (the id is also the ground truth, read back when asked for;
//    surface_fragment.glsl);
// 2. shading: one full-screen triangle shades every pixel once from the surface (the world point
//    is rebuilt from the depth) and the terrain's light map; then the sky, in the pixels that pass
//    1 left at the far depth.
// The view is drawn upside down (rows top first), so that readback needs no flip.
#pragma once

#include <Eigen/Geometry>
#include <utility>
#include <vector>

#include "sim/camera_model.h"
#include "sim/camera_params.h"
#include "sim/render/geometry.h"
#include "sim/render/sun_bake.h"

namespace roverloop::sim::render {

struct DrawCounts {  // triangles drawn
  size_t terrain = 0, rocks = 0, rover = 0;
};

class Passes {
 public:
  // Links the programs and creates the framebuffers of a width x height view.
  Passes(int width, int height);

  // Pass 1 into the surface framebuffer, from the pinhole camera K at X_WC with the rover at
  // X_WB: tiles outside the view are culled, each visible tile drawn at the level and with the
  // rocks its distance calls for; pixels that nothing covers keep the sky's id.
  DrawCounts geometry(const SceneGeometry& scene, const CameraParams& p, const Intrinsics& K,
                      const Eigen::Isometry3d& X_WC, const Eigen::Isometry3d& X_WB);
  // Pass 2 into the colour framebuffer (RGBA8), from pass 1's surface and the light map.
  void shade(const LightMap& light, const CameraParams& p, const Intrinsics& K,
             const Eigen::Isometry3d& X_WC);

  // CV_32FC2-like: depth, id + light / 2 (the integer part is the id)
  GLuint surface_fbo() const { return fbo_; }
  GLuint colour_fbo() const { return shade_fbo_; }

 private:
  Program terrain_program_, object_program_;  // pass 1
  Program shade_program_, sky_program_;       // pass 2: the ground's and the sky's pixels
  GLuint empty_vao_ = 0;                      // the full-screen triangle has no vertex buffer
  GLuint fbo_ = 0, surface_tex_ = 0, depth_rb_ = 0;   // pass 1
  GLuint shade_fbo_ = 0, colour_rb_ = 0;              // pass 2
  std::vector<std::pair<float, const Tile*>> shown_;  // visible tiles by distance, this view
  std::vector<GLsizei> batch_counts_;                 // index runs to draw in one call
  std::vector<const void*> batch_offsets_;
};

}  // namespace roverloop::sim::render
