// The rock field: sizes from the Golombek–Rapp model (docs/domain.md section 1) with total cover k,
// a Poisson count between d_min and d_max, uniform positions (optionally with a hard-core
// spacing), height/diameter and burial as parameters, plus explicit rocks. Each rock is an
// irregular convex polyhedron: angular (few, strongly perturbed vertices) or rounded.
#pragma once

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "sim/mesh.h"
#include "sim/terrain.h"
#include "sim/world_params.h"

namespace roverloop::sim {

// Golombek–Rapp: cumulative fractional area F_k(D) = k exp(-q D), q = 1.79 + 0.152 / k, and the
// cumulative number per m^2 N(>=D) = (4 k q / pi) (exp(-q D) / D - q E1(q D)).
double gr_q(double k);
double gr_area_fraction(double k, double d_m);
double gr_number_per_m2(double k, double d_m);
double exponential_integral_e1(double x);

struct Rock {
  int id = 0;            // 1..n; 0 is the terrain
  Eigen::Vector3d base;  // centre of the footprint on the ground (z = ground height)
  double yaw_rad = 0.0;
  double diameter_m = 0.0;
  double height_m = 0.0;  // above the ground (after burial)
  double buried_m = 0.0;
  bool angular = false;
  bool explicit_rock = false;
  Mesh mesh;                          // in the rock frame: origin at `base`, z up, yaw applied
  std::vector<Eigen::Vector3f> hull;  // convex hull points (rock frame) for physics
};

// The flat-shaded convex hull of `points`; its corners go to `hull_points` when given.
Mesh convex_hull_mesh(const std::vector<Eigen::Vector3f>& points,
                      std::vector<Eigen::Vector3f>* hull_points = nullptr);

// A coarse stand-in for a rock seen from afar: the hull of its extreme points along ten
// directions (at most 16 triangles), in the rock frame.
Mesh coarse_rock_mesh(const Rock& rock);

// A convex rock of diameter d and total height h (the part below z = 0 is buried).
void make_rock_shape(double d, double h, double buried, bool angular, std::mt19937_64& rng,
                     Rock& rock);

// Throws std::runtime_error when p.mesh_library is set and holds no readable mesh.
std::vector<Rock> generate_rocks(const RockParams& p, const Terrain& terrain,
                                 const StartPose& start, uint64_t seed);

// Replaces a rock's shape by `m` scaled to its diameter and height (base at z = -buried).
void shape_from_mesh(const Mesh& m, Rock& rock);

// Realised and expected cover per size bin, for `roverloop world` and the tests.
struct CoverBin {
  double d_lo, d_hi;
  int count;
  double realised;  // sum of footprint areas / area
  double expected;  // F_k(d_lo) - F_k(d_hi)
};
std::vector<CoverBin> cover_by_bin(const std::vector<Rock>& rocks, double k, double area_m2,
                                   const std::vector<double>& edges);

}  // namespace roverloop::sim
