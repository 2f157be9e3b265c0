#include "sim/rock_field.h"

#include <gtest/gtest.h>

namespace roverloop::sim {
namespace {

TEST(GolombekRapp, NumberDensityMatchesTheCheckValues) {
  // docs/domain.md section 1
  EXPECT_NEAR(gr_number_per_m2(0.05, 0.1), 1.03, 0.01);
  EXPECT_NEAR(gr_number_per_m2(0.05, 0.3), 0.080, 0.001);
  EXPECT_NEAR(gr_number_per_m2(0.16, 0.1), 2.76, 0.01);
  EXPECT_NEAR(gr_number_per_m2(0.16, 0.3), 0.361, 0.002);
  EXPECT_NEAR(gr_number_per_m2(0.30, 0.1), 4.73, 0.02);
  EXPECT_NEAR(gr_number_per_m2(0.30, 0.3), 0.699, 0.003);
  EXPECT_NEAR(exponential_integral_e1(1.0), 0.219383934, 1e-8);
  EXPECT_NEAR(exponential_integral_e1(0.1), 1.822923958, 1e-8);
}

class CoverTest : public testing::TestWithParam<double> {};

TEST_P(CoverTest, RealisedCoverPerBinMatchesFkWithinPoissonScatter) {
  const double k = GetParam();
  TerrainParams tp;
  tp.size_m = 62.0;
  tp.rms_slope_deg = 0.0;
  const Terrain terrain(tp, 3);
  RockParams rp;
  rp.k = k;
  rp.d_max_m = 2.0;
  rp.clear_radius_m = 0.0;
  const auto rocks = generate_rocks(rp, terrain, StartPose{}, 11);
  const double side = 2 * terrain.half_size() - rp.d_max_m;
  const std::vector<double> edges = {0.1, 0.2, 0.4, 0.8, 2.0};
  for (const CoverBin& b : cover_by_bin(rocks, k, side * side, edges)) {
    // cover = count x mean footprint: its Poisson scatter is about expected / sqrt(count)
    const double expected_count =
        side * side * (gr_number_per_m2(k, b.d_lo) - gr_number_per_m2(k, b.d_hi));
    const double sigma = b.expected / std::sqrt(std::max(expected_count, 1.0));
    EXPECT_NEAR(b.realised, b.expected, 4 * sigma + 1e-4)
        << "k " << k << " bin " << b.d_lo << ".." << b.d_hi << " count " << b.count;
  }
}

INSTANTIATE_TEST_SUITE_P(SeveralK, CoverTest, testing::Values(0.02, 0.05, 0.16));

TEST(RockField, SpacingClearZoneAndShapes) {
  TerrainParams tp;
  tp.size_m = 20.0;
  const Terrain terrain(tp, 1);
  RockParams rp;
  rp.k = 0.1;
  rp.min_spacing_m = 0.2;
  rp.clear_radius_m = 2.0;
  const auto rocks = generate_rocks(rp, terrain, StartPose{}, 5);
  ASSERT_GT(rocks.size(), 50u);
  for (size_t i = 0; i < rocks.size(); ++i) {
    const Rock& a = rocks[i];
    EXPECT_GE(a.base.head<2>().norm(), 2.0 + 0.5 * a.diameter_m - 1e-9);
    EXPECT_GE(a.height_m / (a.height_m + a.buried_m), 0.8 - 1e-9);
    EXPECT_NEAR(a.base.z(), terrain.height(a.base.x(), a.base.y()), 1e-9);
    float top = -1;
    for (const auto& v : a.mesh.vertices) top = std::max(top, v.z());
    EXPECT_NEAR(top, a.height_m, 1e-4);
    EXPECT_GE(a.mesh.triangles(), 8u);
    for (size_t j = 0; j < i; ++j)
      EXPECT_GE((a.base - rocks[j].base).head<2>().norm(),
                0.5 * (a.diameter_m + rocks[j].diameter_m) + 0.2 - 1e-9);
  }
}

TEST(RockField, ShapesFromTheShippedMeshLibrary) {
  TerrainParams tp;
  tp.size_m = 12.0;
  const Terrain terrain(tp, 1);
  RockParams rp;
  rp.mesh_library = std::string(ROVERLOOP_SOURCE_DIR) + "/assets/rocks";
  const auto rocks = generate_rocks(rp, terrain, StartPose{}, 5);
  ASSERT_GT(rocks.size(), 20u);
  for (const Rock& r : rocks) {
    Eigen::Vector3f lo = r.mesh.vertices[0], hi = lo;
    for (const auto& v : r.mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    EXPECT_NEAR(hi.z(), r.height_m, 1e-4);
    EXPECT_NEAR(hi.x() - lo.x(), r.diameter_m, 1e-4);
  }
  rp.mesh_library = "/nonexistent";
  EXPECT_THROW(generate_rocks(rp, terrain, StartPose{}, 5), std::runtime_error);
}

}  // namespace
}  // namespace roverloop::sim
