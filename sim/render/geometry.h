// The world's static geometry on the GPU: vertex and index buffers, and the terrain tiles that
// say which index runs to draw at which distance (terrain levels of detail, rocks by size).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "sim/mesh.h"
#include "sim/render/gl.h"

namespace roverloop::sim::render {

struct Box {  // axis-aligned, in the world frame
  Eigen::Vector3f lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
  void add(const Eigen::Vector3f& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  bool empty() const { return lo.x() > hi.x(); }
};

struct Range {  // a run of indices in an element buffer
  size_t first = 0;
  GLsizei count = 0;
};

// A square of terrain cells with its index runs at strides 1, 2, 4, ... (each run carries
// skirts along its edges so that neighbours at other strides leave no cracks) and the rocks
// whose centre lies on it.
struct Tile {
  Box box;                           // terrain and its rocks
  std::vector<Range> levels;         // by stride 1, 2, 4, ...
  std::vector<float> level_error;    // by stride: largest height gap to the full grid (m)
  std::vector<float> switch_m;       // by stride: drawn from this distance of the nearest point
  Range rocks;                       // sorted by decreasing diameter
  Range coarse;                      // the same rocks, coarse stand-ins, in the same order
  std::vector<float> diameters;      // of those rocks (m)
  std::vector<GLsizei> ends;         // index count up to and including each rock
  std::vector<GLsizei> coarse_ends;  // the same in `coarse`
};

// One vertex array: a vertex buffer of kFloatsPerVertex floats a vertex, an index buffer.
struct GlDraw {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei count = 0;
  std::vector<float> vertices;  // kept for the rocks, whose shadow factors are set after baking
};

constexpr int kFloatsPerVertex = 8;  // position, normal, then id and shadow factor (rocks,
                                     // rover) or coarser height and morph start (terrain)

// The whole static scene: one draw each for the terrain, the rocks and the rover.
struct SceneGeometry {
  GlDraw terrain, rocks, rover;
  std::vector<Tile> tiles;  // row-major over the terrain, kTileCells cells a side
};

// Uploads vertices (kFloatsPerVertex each) and triangle indices into a new vertex array.
GlDraw upload(std::vector<float> v, const std::vector<uint32_t>& idx);

// Appends a vertex with id `id` and shadow factor 1 (lit).
void push_vertex(std::vector<float>& v, const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                 float id);

// A mesh as one draw, every vertex with id `id` (normals default to +z where the mesh has none).
GlDraw build_mesh(const Mesh& m, float id);

// Deletes the scene's buffers and vertex arrays from the current context and empties it.
void release(SceneGeometry& scene);

// Draws one index run of the bound vertex array.
void draw_range(const Range& r);

}  // namespace roverloop::sim::render
