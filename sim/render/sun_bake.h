// The sun's light on the static world, computed once at start: a shadow map from the sun
// (terrain and rocks), then the terrain's light map drawn from above (Lambert x shadow, sampled
// at the world xy by the shading pass) and each rock vertex's shadow factor.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "sim/camera_params.h"
#include "sim/render/bake_cache.h"
#include "sim/render/geometry.h"
#include "sim/world.h"

namespace roverloop::sim::render {

// Unit vector towards the sun (world frame) from its azimuth and elevation.
Eigen::Vector3f sun_direction(const CameraParams& p);

// An orthographic view from the sun that holds `box`; maps to GL clip space.
Eigen::Matrix4f sun_view_projection(const Eigen::Vector3f& sun, const Box& box);

// The fraction of a 2x2 texel footprint of the sun's depth map (size x size, row-major) that
// sees `p` (bilinear percentage-closer filtering, as sampler2DShadow with GL_LINEAR does).
float sun_sees(const std::vector<float>& depth, int size, const Eigen::Matrix4f& light_vp,
               const Eigen::Vector3f& p, float bias);

struct LightMap {
  GLuint texture = 0;  // GL_R8, light_map_px a side over the whole terrain, mip-mapped
  Eigen::Vector4f xy = Eigen::Vector4f::Zero();  // world xy -> texture coordinates: scale, offset
  bool cached = false;                           // loaded from a BakeCache, not baked
};

// The bake's two programs, linked by its first use and kept with the context: a renderer made
// from a prepared context (Renderer::prepare) finds them compiled.
struct BakePrograms {
  GLuint shadow = 0, light = 0;
};

// Bakes the light: returns the terrain's light map and writes the rocks' shadow factors into
// their vertex buffer (the CPU copies of the terrain's and the rocks' vertices are freed).
// shadow_map_px = 0: no shadows, Lambert only. With a cache, loads the light baked before for
// this scene and sun when there is one, and keeps what it bakes otherwise. Leaves the light map
// bound to GL_TEXTURE0.
LightMap bake_light(const CameraParams& p, const World& world, SceneGeometry& scene,
                    BakePrograms& programs, const BakeCache* cache = nullptr);

}  // namespace roverloop::sim::render
