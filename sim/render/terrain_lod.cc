#include "sim/render/terrain_lod.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace roverloop::sim::render {

namespace {

// Sample positions i0, i0 + s, ... up to and including i1.
std::vector<int> samples(int i0, int i1, int s) {
  std::vector<int> out;
  for (int i = i0; i < i1; i += s) out.push_back(i);
  out.push_back(i1);
  return out;
}

// The full-detail height grid, n x n samples.
struct Grid {
  const Mesh& full;
  int n;
  size_t at(int i, int j) const { return static_cast<size_t>(j) * n + i; }
  float z(int i, int j) const { return full.vertices[at(i, j)].z(); }
};

// One tile's sample columns and rows at each level (stride 1, 2, 4, ... up to the tile's side).
struct TileLevels {
  int i0, i1, j0, j1;  // the tile's grid points, inclusive
  std::vector<std::vector<int>> xs, ys;

  TileLevels(int i0_, int i1_, int j0_, int j1_) : i0(i0_), i1(i1_), j0(j0_), j1(j1_) {
    for (int s = 1;; s *= 2) {
      xs.push_back(samples(i0, i1, s));
      ys.push_back(samples(j0, j1, s));
      if (s >= std::max(i1 - i0, j1 - j0)) break;
    }
  }
  size_t size() const { return xs.size(); }

  // level k's surface at grid point (i, j): its cell's two triangles (diagonal p-d)
  float surface(const Grid& g, size_t k, int i, int j) const {
    const auto a = std::upper_bound(xs[k].begin(), xs[k].end() - 1, i) - xs[k].begin() - 1;
    const auto b = std::upper_bound(ys[k].begin(), ys[k].end() - 1, j) - ys[k].begin() - 1;
    const int x0 = xs[k][a], x1 = xs[k][a + 1], y0 = ys[k][b], y1 = ys[k][b + 1];
    const float u = static_cast<float>(i - x0) / static_cast<float>(x1 - x0);
    const float w = static_cast<float>(j - y0) / static_cast<float>(y1 - y0);
    const float zp = g.z(x0, y0), zq = g.z(x1, y0), zc = g.z(x0, y1), zd = g.z(x1, y1);
    return u >= w ? zp + u * (zq - zp) + w * (zd - zq) : zp + w * (zc - zp) + u * (zd - zc);
  }

  // each level's largest height gap to the full grid, made to grow by 1 / (1 - morph) per level
  // so that a level has finished morphing before the next one morphs
  std::vector<float> errors(const Grid& g) const {
    std::vector<float> out(size(), 0.f);
    for (size_t k = 1; k < size(); ++k) {
      float e = 0;
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) e = std::max(e, std::abs(g.z(i, j) - surface(g, k, i, j)));
      out[k] = std::max(e, out[k - 1] / (1 - kMorphFraction));
    }
    return out;
  }
};

// Appends one level of one tile to the shared buffers: its grid, then its skirts.
class LevelBuilder {
 public:
  LevelBuilder(const Grid& g, const TileLevels& t, size_t k, float morph_from,
               std::vector<float>& v, std::vector<uint32_t>& idx)
      : g_(g), t_(t), k_(k), morph_from_(morph_from), X_(t.xs[k]), Y_(t.ys[k]), v_(v), idx_(idx) {}

  void grid() {
    base_ = static_cast<uint32_t>(v_.size() / kFloatsPerVertex);
    for (int y : Y_)
      for (int x : X_) vertex(x, y, 0.f);
    for (size_t b = 0; b + 1 < Y_.size(); ++b)
      for (size_t a = 0; a + 1 < X_.size(); ++a) {
        const uint32_t p = at(a, b), q = at(a + 1, b), c = at(a, b + 1), d = at(a + 1, b + 1);
        idx_.insert(idx_.end(), {p, q, d, p, d, c});
      }
  }

  // Skirts: each edge segment hangs a vertical strip `depth` below the surface, deep enough to
  // cover the gap to a neighbour drawn at another level. A crack is only ever seen from outside
  // the tile whose skirt fills it, so skirts face outwards (the view culls back faces): walking
  // an edge along +x or +y, the tile is on the left of north and west.
  void skirts(float depth) {
    skirt(true, 0, false, depth);               // south
    skirt(true, Y_.size() - 1, true, depth);    // north
    skirt(false, 0, true, depth);               // west
    skirt(false, X_.size() - 1, false, depth);  // east
  }

 private:
  uint32_t vertex(int i, int j, float drop) {  // drop: below the surface (skirts)
    const uint32_t id = static_cast<uint32_t>(v_.size() / kFloatsPerVertex);
    const Eigen::Vector3f& p = g_.full.vertices[g_.at(i, j)];
    const Eigen::Vector3f& nrm = g_.full.normals[g_.at(i, j)];
    const float coarse = k_ + 1 < t_.size() ? t_.surface(g_, k_ + 1, i, j) : p.z();
    v_.insert(v_.end(),
              {p.x(), p.y(), p.z() - drop, nrm.x(), nrm.y(), nrm.z(), coarse - drop, morph_from_});
    return id;
  }
  uint32_t at(size_t a, size_t b) const { return base_ + static_cast<uint32_t>(b * X_.size() + a); }

  void skirt(bool along_x, size_t fixed, bool outward, float depth) {
    const size_t len = along_x ? X_.size() : Y_.size();
    for (size_t e = 0; e + 1 < len; ++e) {
      const size_t a0 = along_x ? e : fixed, b0 = along_x ? fixed : e;
      const size_t a1 = along_x ? e + 1 : fixed, b1 = along_x ? fixed : e + 1;
      const uint32_t a = at(a0, b0), b = at(a1, b1);
      const uint32_t a_low = vertex(X_[a0], Y_[b0], depth);
      const uint32_t b_low = vertex(X_[a1], Y_[b1], depth);
      if (outward)
        idx_.insert(idx_.end(), {a, b, b_low, a, b_low, a_low});
      else
        idx_.insert(idx_.end(), {a, b_low, b, a, a_low, b_low});
    }
  }

  const Grid& g_;
  const TileLevels& t_;
  size_t k_;
  float morph_from_;
  const std::vector<int>&X_, &Y_;
  std::vector<float>& v_;
  std::vector<uint32_t>& idx_;
  uint32_t base_ = 0;
};

// One tile: its bounds, its levels' errors and switch distances, and each level's index run.
Tile build_tile(const Grid& g, int i0, int i1, int j0, int j1, double fx, double lod_error_px,
                std::vector<float>& v, std::vector<uint32_t>& idx) {
  Tile tile;
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) tile.box.add(g.full.vertices[g.at(i, j)]);
  const TileLevels levels(i0, i1, j0, j1);
  const size_t n = levels.size();
  tile.level_error = levels.errors(g);
  auto switch_m = [&](size_t k) {  // distance from which level k is drawn
    return k < n && lod_error_px > 0 ? static_cast<float>(tile.level_error[k] * fx / lod_error_px)
                                     : std::numeric_limits<float>::max();
  };
  float deepest = 0;
  for (size_t k = 0; k < n; ++k) {
    Range r{idx.size(), 0};
    LevelBuilder level(g, levels, k, (1 - kMorphFraction) * switch_m(k + 1), v, idx);
    level.grid();
    const float depth = 2 * tile.level_error[std::min(k + 1, n - 1)] + kSkirtMargin;
    deepest = std::max(deepest, depth);
    level.skirts(depth);
    r.count = static_cast<GLsizei>(idx.size() - r.first);
    tile.levels.push_back(r);
    tile.switch_m.push_back(switch_m(k));
  }
  tile.box.lo.z() -= deepest;
  return tile;
}

}  // namespace

GlDraw build_terrain(const Terrain& t, double fx, double lod_error_px, std::vector<Tile>& tiles) {
  const Mesh full = t.mesh(1);
  const Grid g{full, t.samples()};
  std::vector<float> v;
  std::vector<uint32_t> idx;
  const int cells = g.n - 1, per_side = (cells + kTileCells - 1) / kTileCells;
  for (int tj = 0; tj < per_side; ++tj)
    for (int ti = 0; ti < per_side; ++ti) {
      const int i0 = ti * kTileCells, i1 = std::min(cells, i0 + kTileCells);
      const int j0 = tj * kTileCells, j1 = std::min(cells, j0 + kTileCells);
      tiles.push_back(build_tile(g, i0, i1, j0, j1, fx, lod_error_px, v, idx));
    }
  return upload(v, idx);
}

size_t terrain_level(const Tile& tile, float distance_m) {
  size_t level = 0;
  while (level + 1 < tile.levels.size() && tile.switch_m[level + 1] <= distance_m) ++level;
  return level;
}

}  // namespace roverloop::sim::render
