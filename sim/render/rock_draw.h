// The rocks on the GPU: all in one buffer (ids per vertex), grouped by the terrain tile under
// their centre and sorted by decreasing size within it, each rock twice: full detail and a
// coarse hull. A frame then draws a prefix of each tile's rocks by their projected size.
#pragma once

#include <vector>

#include "sim/render/geometry.h"
#include "sim/world.h"

namespace roverloop::sim::render {

// Builds the rocks' draw and fills each tile's rock runs (the tiles of build_terrain). Returns
// an empty draw when there are no rocks.
GlDraw build_rocks(const World& world, std::vector<Tile>& tiles);

// The index runs that draw a tile's rocks seen from `distance_m`: rocks projecting over
// coarse_px at full detail, those over min_px as coarse hulls, the rest not at all. fx: the
// rendered camera's focal length (px).
struct RockRuns {
  Range full, coarse;
};
RockRuns rocks_to_draw(const Tile& tile, float distance_m, float fx, double min_px,
                       double coarse_px);

}  // namespace roverloop::sim::render
