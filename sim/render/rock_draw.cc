#include "sim/render/rock_draw.h"

#include <algorithm>

#include "sim/render/terrain_lod.h"

namespace roverloop::sim::render {

GlDraw build_rocks(const World& world, std::vector<Tile>& tiles) {
  const Terrain& t = world.terrain();
  const int cells = t.samples() - 1, per_side = (cells + kTileCells - 1) / kTileCells;
  auto tile_of = [&](double x, double y) {
    auto cell = [&](double c) {
      return std::clamp(static_cast<int>((c + t.half_size()) / t.spacing()) / kTileCells, 0,
                        per_side - 1);
    };
    return cell(y) * per_side + cell(x);
  };
  std::vector<std::vector<const Rock*>> by_tile(tiles.size());
  for (const Rock& r : world.rocks()) by_tile[tile_of(r.base.x(), r.base.y())].push_back(&r);
  for (auto& rocks : by_tile)
    std::stable_sort(rocks.begin(), rocks.end(),
                     [](const Rock* a, const Rock* b) { return a->diameter_m > b->diameter_m; });
  std::vector<float> v;
  std::vector<uint32_t> idx;
  auto add = [&](const Rock& r, const Mesh& rock_frame, Tile& tile) {
    Mesh m;
    append_transformed(m, rock_frame, world.rock_pose(r).cast<float>());
    const uint32_t base = static_cast<uint32_t>(v.size() / kFloatsPerVertex);
    for (size_t i = 0; i < m.vertices.size(); ++i) {
      push_vertex(v, m.vertices[i], m.normals[i], static_cast<float>(r.id));
      tile.box.add(m.vertices[i]);
    }
    for (uint32_t i : m.indices) idx.push_back(base + i);
  };
  for (size_t k = 0; k < tiles.size(); ++k) {
    Tile& tile = tiles[k];
    tile.rocks.first = idx.size();
    for (const Rock* r : by_tile[k]) {
      add(*r, r->mesh, tile);
      tile.diameters.push_back(static_cast<float>(r->diameter_m));
      tile.ends.push_back(static_cast<GLsizei>(idx.size() - tile.rocks.first));
    }
    tile.rocks.count = static_cast<GLsizei>(idx.size() - tile.rocks.first);
    tile.coarse.first = idx.size();
    for (const Rock* r : by_tile[k]) {
      add(*r, coarse_rock_mesh(*r), tile);
      tile.coarse_ends.push_back(static_cast<GLsizei>(idx.size() - tile.coarse.first));
    }
    tile.coarse.count = static_cast<GLsizei>(idx.size() - tile.coarse.first);
  }
  if (idx.empty()) return {};
  return upload(v, idx);
}

RockRuns rocks_to_draw(const Tile& tile, float distance_m, float fx, double min_px,
                       double coarse_px) {
  auto rocks_over = [&](double px) {  // how many of the tile's rocks project over px
    const float d_min = static_cast<float>(px) * distance_m / fx;
    return static_cast<size_t>(std::partition_point(tile.diameters.begin(), tile.diameters.end(),
                                                    [&](float dia) { return dia >= d_min; }) -
                               tile.diameters.begin());
  };
  RockRuns runs;
  const size_t n_drawn = rocks_over(min_px);
  const size_t n_full = std::min(n_drawn, rocks_over(coarse_px));
  if (n_full) runs.full = {tile.rocks.first, tile.ends[n_full - 1]};
  if (n_drawn > n_full) {
    const GLsizei from = n_full ? tile.coarse_ends[n_full - 1] : 0;
    runs.coarse = {tile.coarse.first + static_cast<size_t>(from),
                   tile.coarse_ends[n_drawn - 1] - from};
  }
  return runs;
}

}  // namespace roverloop::sim::render
