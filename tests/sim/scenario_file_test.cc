#include "sim/scenario_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sim/world_params.h"

namespace roverloop::sim {
namespace {

std::string write(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::string& path, const std::vector<std::string>& set = {}) {
  try {
    read_scenario<WorldScenario>(load_layered(path, set), path);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioFile, LayersDefaultsFileAndOverrides) {
  const std::string p = write("layers.yaml", "seed: 4\nworld:\n  rocks:\n    k: 0.1\n");
  const WorldScenario s =
      read_scenario<WorldScenario>(load_layered(p, {"world.rocks.k=0.16", "rover.mass_kg=7"}), p);
  EXPECT_EQ(s.seed, 4);
  EXPECT_DOUBLE_EQ(s.world.rocks.k, 0.16);
  EXPECT_DOUBLE_EQ(s.rover.mass_kg, 7.0);
  EXPECT_DOUBLE_EQ(s.world.gravity_mps2, 3.71);  // the documented default
  // the dump reads back to the same scenario
  const std::string d = write("dump.yaml", dump_scenario(s));
  const WorldScenario t = read_scenario<WorldScenario>(load_layered(d, {}), d);
  EXPECT_EQ(dump_scenario(t), dump_scenario(s));
}

TEST(ScenarioFile, ErrorsNameFileLineKeyAndRange) {
  const std::string unknown = write("unknown.yaml", "seed: 1\nworld:\n  rocks:\n    kk: 0.1\n");
  EXPECT_EQ(error_of(unknown).rfind(unknown + ":4: unknown key 'world.rocks.kk'", 0), 0u)
      << error_of(unknown);
  const std::string type = write("type.yaml", "world:\n  rocks:\n    k: lots\n");
  EXPECT_EQ(error_of(type), type + ":3: world.rocks.k must be a number, got 'lots'");
  const std::string range = write("range.yaml", "world:\n  rocks:\n    k: 0.9\n");
  EXPECT_EQ(error_of(range),
            range + ":3: world.rocks.k = 0.9 is out of range: allowed 0.001 .. 0.6");
  const std::string whole = write("whole.yaml", "seed: 1.5\n");
  EXPECT_NE(error_of(whole).find("seed must be a whole number"), std::string::npos);
  const std::string ok = write("ok.yaml", "seed: 1\n");
  EXPECT_NE(error_of(ok, {"world.rocks.q=1"}).find("(a --set override)"), std::string::npos);
  EXPECT_NE(error_of(ok, {"world.rocks.k"}).find("expected path.to.field=value"),
            std::string::npos);
  const std::string syntax = write("syntax.yaml", "world: [1, 2\n");
  EXPECT_NE(error_of(syntax).find("YAML syntax error"), std::string::npos);
  EXPECT_NE(error_of("/no/such.yaml").find("no such scenario file"), std::string::npos);
}

}  // namespace
}  // namespace roverloop::sim
