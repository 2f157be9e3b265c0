// The terrain as tiles with levels of detail (strides 1, 2, 4, ...) in one vertex buffer and one
// index buffer. Each level of a tile has vertices of its own, which carry the height of the next
// coarser level at their place and the distance at which they start to morph into it: a tile
// that switches level has already taken the coarser shape, so nothing pops (the navigator would
// see a jump as flow). Levels switch where their height error projects to lod_error_px.
#pragma once

#include <vector>

#include "sim/render/geometry.h"
#include "sim/terrain.h"

namespace roverloop::sim::render {

constexpr int kTileCells = 16;          // cells a tile side
constexpr float kSkirtMargin = 0.02f;   // m, skirt depth beyond the gap it covers
constexpr float kMorphFraction = 0.3f;  // a terrain level morphs into the next one over the
                                        // last 30 % of the distance before it switches

// Builds the terrain's draw and its tiles (appended to `tiles`, row-major). fx: the rendered
// camera's focal length (px), which turns a height error into pixels at a distance.
GlDraw build_terrain(const Terrain& t, double fx, double lod_error_px, std::vector<Tile>& tiles);

// The level a tile is drawn at from `distance_m` (of its nearest point): the coarsest whose
// switch distance is passed.
size_t terrain_level(const Tile& tile, float distance_m);

}  // namespace roverloop::sim::render
