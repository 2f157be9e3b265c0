// The ground: a heightfield generated from the scenario's seed — fractional-Brownian relief
// scaled to an RMS slope at a 1 m baseline, optional bowl craters with rims, an optional
// constant incline (docs/domain.md section 2). z is up; the grid is centred on the origin.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/mesh.h"
#include "sim/world_params.h"

namespace roverloop::sim {

struct Crater {
  double x_m, y_m, diameter_m;
};

class Terrain {
 public:
  Terrain(const TerrainParams& p, uint64_t seed);

  int samples() const { return n_; }  // per side
  double spacing() const { return p_.spacing_m; }
  double half_size() const { return 0.5 * (n_ - 1) * p_.spacing_m; }
  const std::vector<float>& heights() const { return h_; }  // [j * n + i], x = i, y = j
  float min_height() const { return min_; }
  float max_height() const { return max_; }
  const std::vector<Crater>& craters() const { return craters_; }

  // Height at (x, y) on the same triangles Bullet collides with; clamped at the edge.
  double height(double x, double y) const;
  // Upward unit normal, from height differences over +-radius_m (default: one grid cell).
  Eigen::Vector3d normal(double x, double y, double radius_m = 0.0) const;
  // RMS slope (deg) of the relief at a baseline, measured along x and y (a check of the model).
  double rms_slope_deg(double baseline_m) const;

  // The render/export mesh, every `stride`-th sample (1 = full resolution).
  Mesh mesh(int stride = 1) const;

 private:
  float at(int i, int j) const { return h_[static_cast<size_t>(j) * n_ + i]; }
  TerrainParams p_;
  int n_;
  std::vector<float> h_;
  float min_ = 0, max_ = 0;
  std::vector<Crater> craters_;
};

}  // namespace roverloop::sim
