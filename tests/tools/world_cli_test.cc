// `roverloop world`: statistics, export, --set, --dump-config and its errors, end to end.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cli.h"
#include "sim/mesh.h"

namespace fs = std::filesystem;

namespace {

using roverloop::testing_cli::run;

const std::string kDefault = std::string(ROVERLOOP_SOURCE_DIR) + "/scenarios/default.yaml";

TEST(WorldCli, PrintsStatisticsAndExportsTheScene) {
  const fs::path glb = fs::path(testing::TempDir()) / "roverloop_world.glb";
  const fs::path obj = fs::path(testing::TempDir()) / "roverloop_world.obj";
  auto [st, out] = run("world " + kDefault + " --export " + glb.string());
  ASSERT_EQ(st, 0) << out;
  EXPECT_NE(out.find("F_k expected"), std::string::npos) << out;
  EXPECT_NE(out.find("rocks: "), std::string::npos);
  ASSERT_TRUE(fs::exists(glb));
  std::tie(st, out) =
      run("world " + kDefault + " --set world.rocks.k=0.02 --export " + obj.string());
  ASSERT_EQ(st, 0) << out;
  EXPECT_NE(out.find("k = 0.020"), std::string::npos) << out;
  // the export reads back: terrain (301^2 vertices) + rocks + rover
  const roverloop::sim::Mesh m = roverloop::sim::load_mesh(obj.string());
  EXPECT_GT(m.triangles(), 2u * 300 * 300);
}

// --map and --export into folders that do not exist yet create them, as run and record do.
TEST(WorldCli, MapAndExportCreateTheirFolders) {
  const fs::path d = fs::path(testing::TempDir()) / "roverloop_world_new_folder";
  fs::remove_all(d);
  const std::string plain = std::string(ROVERLOOP_SOURCE_DIR) + "/scenarios/open_plain.yaml";
  auto [st, out] = run("world " + plain + " --map " + (d / "maps" / "map.png").string() +
                       " --export " + (d / "scenes" / "scene.ply").string());
  ASSERT_EQ(st, 0) << out;
  EXPECT_TRUE(fs::exists(d / "maps" / "map.png"));
  EXPECT_TRUE(fs::exists(d / "scenes" / "scene.ply"));
}

TEST(WorldCli, DumpConfigIsTheResolvedScenario) {
  auto [st, out] = run("world " + kDefault + " --dump-config --set rover.mass_kg=6.5");
  ASSERT_EQ(st, 0) << out;
  EXPECT_NE(out.find("mass_kg: 6.5"), std::string::npos) << out;
  EXPECT_NE(out.find("gravity_mps2: 3.71"), std::string::npos) << out;
}

TEST(WorldCli, BadScenarioGetsOneLineAndExitTwo) {
  const fs::path bad = fs::path(testing::TempDir()) / "roverloop_bad.yaml";
  std::ofstream(bad) << "world:\n  rocks:\n    k: -1\n";
  auto [st, out] = run("world " + bad.string());
  EXPECT_EQ(st, 2);
  EXPECT_EQ(out, "roverloop: error: " + bad.string() +
                     ":3: world.rocks.k = -1 is out of range: allowed 0.001 .. 0.6\n");
  std::tie(st, out) = run("world " + kDefault + " --export /tmp/x.fbx");
  EXPECT_EQ(st, 2);
  EXPECT_NE(out.find("unknown export format"), std::string::npos) << out;
  EXPECT_NE(out.find("--export /tmp/x.fbx:"), std::string::npos) << out;  // the name given
  EXPECT_EQ(out.find(".export-"), std::string::npos) << out;  // not the staging folder's
  std::tie(st, out) = run("world " + kDefault + " --set rover.model=/nonexistent.obj");
  EXPECT_EQ(st, 2) << out;
  EXPECT_NE(out.find("rover.model: /nonexistent.obj: no such mesh file"), std::string::npos) << out;
}

}  // namespace
