#include "sim/rock_field.h"

#include <LinearMath/btConvexHullComputer.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "sim/random.h"

namespace roverloop::sim {

double gr_q(double k) { return 1.79 + 0.152 / k; }
double gr_area_fraction(double k, double d) { return k * std::exp(-gr_q(k) * d); }

double exponential_integral_e1(double x) {
  if (x <= 0) return INFINITY;
  if (x < 1.0) {  // series: -gamma - ln x + sum (-1)^(n+1) x^n / (n n!)
    double sum = 0, term = 1;
    for (int n = 1; n < 60; ++n) {
      term *= -x / n;
      sum -= term / n;
    }
    return -0.57721566490153286 - std::log(x) + sum;
  }
  // continued fraction (modified Lentz)
  double b = x + 1, c = 1e300, d = 1 / b, h = d;
  for (int i = 1; i < 200; ++i) {
    const double a = -static_cast<double>(i) * i;
    b += 2;
    d = 1 / (a * d + b);
    c = b + a / c;
    const double del = c * d;
    h *= del;
    if (std::fabs(del - 1) < 1e-15) break;
  }
  return h * std::exp(-x);
}

double gr_number_per_m2(double k, double d) {
  const double q = gr_q(k);
  return 4 * k * q / M_PI * (std::exp(-q * d) / d - q * exponential_integral_e1(q * d));
}

Mesh convex_hull_mesh(const std::vector<Eigen::Vector3f>& points,
                      std::vector<Eigen::Vector3f>* hull_points) {
  btConvexHullComputer hull;
  hull.compute(points[0].data(), sizeof(Eigen::Vector3f), static_cast<int>(points.size()), 0, 0);
  std::vector<Eigen::Vector3f> corners;
  for (int i = 0; i < hull.vertices.size(); ++i)
    corners.emplace_back(hull.vertices[i].x(), hull.vertices[i].y(), hull.vertices[i].z());
  // flat shading: each face's polygon fanned into triangles, vertices per face
  Mesh mesh;
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  for (const auto& v : corners) centre += v;
  centre /= static_cast<float>(std::max<size_t>(1, corners.size()));
  for (int f = 0; f < hull.faces.size(); ++f) {
    std::vector<Eigen::Vector3f> poly;
    const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[f]];
    const btConvexHullComputer::Edge* e = first;
    do {
      const btVector3& v = hull.vertices[e->getTargetVertex()];
      poly.emplace_back(v.x(), v.y(), v.z());
      e = e->getNextEdgeOfFace();
    } while (e != first && poly.size() < 64);
    if (poly.size() < 3) continue;
    Eigen::Vector3f nrm = (poly[1] - poly[0]).cross(poly[2] - poly[0]);
    if (nrm.dot(poly[0] - centre) < 0) std::reverse(poly.begin(), poly.end());
    nrm = (poly[1] - poly[0]).cross(poly[2] - poly[0]).normalized();
    const uint32_t base = static_cast<uint32_t>(mesh.vertices.size());
    for (const auto& v : poly) {
      mesh.vertices.push_back(v);
      mesh.normals.push_back(nrm);
    }
    for (uint32_t k = 1; k + 1 < poly.size(); ++k)
      mesh.indices.insert(mesh.indices.end(), {base, base + k, base + k + 1});
  }
  if (hull_points) *hull_points = std::move(corners);
  return mesh;
}

Mesh coarse_rock_mesh(const Rock& rock) {
  // the hull's extreme points along the axes and four upper diagonals: at most 10 corners
  static const Eigen::Vector3f kDirections[] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0}, {0, -1, 0},
                                                {0, 0, 1},  {0, 0, -1}, {1, 1, 1}, {-1, 1, 1},
                                                {1, -1, 1}, {-1, -1, 1}};
  std::vector<Eigen::Vector3f> extremes;
  for (const Eigen::Vector3f& d : kDirections) {
    const auto best = std::max_element(
        rock.hull.begin(), rock.hull.end(),
        [&](const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return a.dot(d) < b.dot(d); });
    if (std::find(extremes.begin(), extremes.end(), *best) == extremes.end())
      extremes.push_back(*best);
  }
  if (extremes.size() < 4) return rock.mesh;  // too flat for a hull of its own
  return convex_hull_mesh(extremes);
}

void make_rock_shape(double d, double h, double buried, bool angular, std::mt19937_64& rng,
                     Rock& rock) {
  // points on a unit sphere (Fibonacci spiral), radii perturbed, squashed to the rock's size
  const int n = angular ? 10 + static_cast<int>(uniform01(rng) * 6) : 36;
  const double jitter = angular ? 0.35 : 0.12;
  const double phase = uniform01(rng) * 2 * M_PI;
  const double aspect = 0.75 + 0.5 * uniform01(rng);  // plan-view elongation
  std::vector<btVector3> pts;
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (2.0 * i + 1) / n;
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    const double a = phase + i * M_PI * (3 - std::sqrt(5.0));
    const double s = 1 + jitter * (2 * uniform01(rng) - 1);
    // a flat-bottomed rock: the lower hemisphere is pressed up towards z = 0
    const double zz = z < 0 ? 0.15 * z : z;
    pts.emplace_back(s * r * std::cos(a) * 0.5 * d * aspect, s * r * std::sin(a) * 0.5 * d / aspect,
                     s * zz);
  }
  // scale z so that the top reaches h + buried above the bottom at -buried
  double zmin = 1e9, zmax = -1e9;
  for (const btVector3& p : pts)
    zmin = std::min(zmin, double(p.z())), zmax = std::max(zmax, double(p.z()));
  for (btVector3& p : pts)
    p.setZ(static_cast<btScalar>((p.z() - zmin) / (zmax - zmin) * (h + buried) - buried));

  std::vector<Eigen::Vector3f> points;
  for (const btVector3& p : pts) points.emplace_back(p.x(), p.y(), p.z());
  rock.mesh = convex_hull_mesh(points, &rock.hull);
  rock.diameter_m = d;
  rock.height_m = h;
  rock.buried_m = buried;
  rock.angular = angular;
}

void shape_from_mesh(const Mesh& m, Rock& rock) {
  Eigen::Vector3f lo = m.vertices[0], hi = m.vertices[0];
  for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const Eigen::Vector3f size = (hi - lo).cwiseMax(Eigen::Vector3f::Constant(1e-6f));
  const Eigen::Vector3f target(static_cast<float>(rock.diameter_m),
                               static_cast<float>(rock.diameter_m),
                               static_cast<float>(rock.height_m + rock.buried_m));
  const Eigen::Vector3f scale = target.cwiseQuotient(size);
  const Eigen::Vector3f centre(0.5f * (lo.x() + hi.x()), 0.5f * (lo.y() + hi.y()), lo.z());
  rock.mesh = m;
  for (auto& v : rock.mesh.vertices)
    v = (v - centre).cwiseProduct(scale) - Eigen::Vector3f(0, 0, static_cast<float>(rock.buried_m));
  rock.mesh.compute_normals();
  rock.hull = rock.mesh.vertices;
}

std::vector<Rock> generate_rocks(const RockParams& p, const Terrain& terrain,
                                 const StartPose& start, uint64_t seed) {
  std::mt19937_64 rng = make_rng(seed, "rocks");
  std::vector<Mesh> library;
  if (!p.mesh_library.empty()) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::is_directory(p.mesh_library, ec))
      throw std::runtime_error("world.rocks.mesh_library: " + p.mesh_library + " is not a folder");
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(p.mesh_library))
      if (e.is_regular_file() && e.path().extension() != ".mtl") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) library.push_back(load_mesh(f.string()));
    if (library.empty())
      throw std::runtime_error("world.rocks.mesh_library: " + p.mesh_library +
                               " holds no mesh file");
  }
  std::vector<Rock> rocks;
  auto place = [&](Rock& r, double x, double y) {
    r.base = Eigen::Vector3d(x, y, terrain.height(x, y));
    r.id = static_cast<int>(rocks.size()) + 1;
  };
  for (const ExplicitRock& e : p.explicit_rocks) {
    Rock r;
    std::mt19937_64 shape = make_rng(seed + rocks.size(), "explicit rock");
    make_rock_shape(e.diameter_m, e.height_m, 0.0, e.angular, shape, r);
    r.explicit_rock = true;
    place(r, e.x_m, e.y_m);
    rocks.push_back(std::move(r));
  }
  if (!p.random) return rocks;

  const double side = 2 * terrain.half_size() - p.d_max_m;  // keep rocks on the terrain
  const double area = side * side;
  const double n_lo = gr_number_per_m2(p.k, p.d_min_m), n_hi = gr_number_per_m2(p.k, p.d_max_m);
  std::poisson_distribution<int> count(area * (n_lo - n_hi));
  const int n = count(rng);
  std::vector<double> diam(n);
  for (double& d : diam) {
    // inverse CDF by bisection: N(d) = N(d_max) + u (N(d_min) - N(d_max))
    const double target = n_hi + uniform01(rng) * (n_lo - n_hi);
    double lo = p.d_min_m, hi = p.d_max_m;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (gr_number_per_m2(p.k, mid) > target ? lo : hi) = mid;
    }
    d = 0.5 * (lo + hi);
  }
  // large rocks first, so that the hard-core spacing rejects small ones, not large
  std::sort(diam.begin(), diam.end(), std::greater<>());
  for (double d : diam) {
    for (int attempt = 0; attempt < 30; ++attempt) {
      const double x = (uniform01(rng) - 0.5) * side, y = (uniform01(rng) - 0.5) * side;
      if (std::hypot(x - start.x_m, y - start.y_m) < p.clear_radius_m + 0.5 * d) continue;
      bool ok = true;
      if (p.min_spacing_m > 0)
        for (const Rock& o : rocks)
          if (std::hypot(x - o.base.x(), y - o.base.y()) <
              0.5 * (d + o.diameter_m) + p.min_spacing_m) {
            ok = false;
            break;
          }
      if (!ok) continue;
      Rock r;
      const double hr =
          p.height_ratio_min + uniform01(rng) * (p.height_ratio_max - p.height_ratio_min);
      const double total = hr * d;
      const double buried = uniform01(rng) * p.burial_max * total;
      const bool angular = uniform01(rng) < p.angular_fraction;
      make_rock_shape(d, total - buried, buried, angular, rng, r);
      if (!library.empty()) shape_from_mesh(library[rng() % library.size()], r);
      r.yaw_rad = uniform01(rng) * 2 * M_PI;
      place(r, x, y);
      rocks.push_back(std::move(r));
      break;
    }
  }
  return rocks;
}

std::vector<CoverBin> cover_by_bin(const std::vector<Rock>& rocks, double k, double area_m2,
                                   const std::vector<double>& edges) {
  std::vector<CoverBin> bins;
  for (size_t b = 0; b + 1 < edges.size(); ++b)
    bins.push_back({edges[b], edges[b + 1], 0, 0.0,
                    gr_area_fraction(k, edges[b]) - gr_area_fraction(k, edges[b + 1])});
  for (const Rock& r : rocks) {
    if (r.explicit_rock) continue;
    for (CoverBin& b : bins)
      if (r.diameter_m >= b.d_lo && r.diameter_m < b.d_hi) {
        ++b.count;
        b.realised += M_PI * r.diameter_m * r.diameter_m / 4 / area_m2;
      }
  }
  return bins;
}

}  // namespace roverloop::sim
