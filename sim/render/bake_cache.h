// Baked light kept on disk between renderers of the same world: the bake (the sun's shadow map,
// the terrain's light map and its mip levels, the rocks' shadow factors) is a third of an
// episode's set-up, and a sweep over navigator parameters renders each world once per
// configuration. An entry is keyed by a hash of everything the bake reads (the shaders, the GL
// implementation, the sun, the map sizes, the terrain's vertices (its heights at full detail), the
// rocks' vertices, the tiles' draw ranges), so a renderer that loads one gets the light it would
// have baked, bit for bit.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sim/camera_params.h"
#include "sim/render/geometry.h"
#include "sim/terrain.h"

namespace roverloop::sim::render {

// The bake's results as plain data.
struct BakedLight {
  struct Level {
    int width = 0, height = 0;
    std::vector<uint8_t> texels;  // GL_R8, rows bottom first as GL keeps them
  };
  std::vector<Level> levels;       // the light map's mip levels, full size first
  Eigen::Vector4f xy;              // world xy -> light-map texture coordinates
  std::vector<float> rock_shadow;  // one per rock vertex; empty when the rocks were not shaded
};

// Where renderers keep baked light: `dir`, at most `keep` entries (the newest). gl_info names
// the GL implementation, part of the key.
struct BakeCache {
  std::filesystem::path dir;
  std::string gl_info;
  size_t keep = 16;
};

// The key of the bake of this scene under this sun (and GL implementation, `gl_info`).
uint64_t bake_key(const CameraParams& p, const Terrain& terrain, const SceneGeometry& scene,
                  const std::string& gl_info);

// The entry for `key` in `dir`, or nothing when there is none or it is not whole (a truncated or
// foreign file is a miss, never an error).
std::optional<BakedLight> load_baked_light(const std::filesystem::path& dir, uint64_t key);

// Writes the entry for `key` (whole or not at all: a temporary file renamed into place), then
// removes all but the newest `keep` entries. Best effort: a folder that cannot be written is
// left alone (the next renderer bakes again).
void save_baked_light(const std::filesystem::path& dir, uint64_t key, const BakedLight& light,
                      size_t keep);

}  // namespace roverloop::sim::render
