#include "sim/scenario_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "sim/scenario.h"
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

TEST(ScenarioFile, ANavPresetSetsItsValuesAndTheFileOverridesThem) {
  // the preset applies first wherever it stands in the block; the fields given override it
  const std::string p = write("preset.yaml",
                              "nav:\n  ground: {min_height_m: 0.1}\n  preset: robust\n"
                              "  heading: {goal_deg: 30}\n");
  const Scenario s = read_scenario<Scenario>(load_layered(p, {}), p);
  EXPECT_EQ(s.nav.preset, "robust");
  EXPECT_TRUE(s.nav.ground.enabled);
  EXPECT_TRUE(s.nav.derotate.enabled);
  EXPECT_TRUE(s.nav.heading.enabled);
  EXPECT_GT(s.nav.lk.max_fb_px, 0.0);
  EXPECT_DOUBLE_EQ(s.nav.ground.min_height_m, 0.1);
  EXPECT_DOUBLE_EQ(s.nav.heading.goal_deg, 30.0);
  // the dump shows what the preset set, and reads back to the same scenario
  const std::string dump = dump_scenario(s);
  EXPECT_NE(dump.find("preset: robust"), std::string::npos);
  const std::string d = write("preset_dump.yaml", dump);
  EXPECT_EQ(dump_scenario(read_scenario<Scenario>(load_layered(d, {}), d)), dump);
  // the default is the paper's method, and --set can choose a preset
  const std::string e = write("empty.yaml", "seed: 1\n");
  const Scenario paper = read_scenario<Scenario>(load_layered(e, {}), e);
  EXPECT_EQ(paper.nav.preset, "paper");
  EXPECT_FALSE(paper.nav.ground.enabled);
  EXPECT_FALSE(paper.nav.derotate.enabled);
  EXPECT_TRUE(
      read_scenario<Scenario>(load_layered(e, {"nav.preset=robust"}), e).nav.ground.enabled);
}

TEST(ScenarioFile, AnUnknownPresetNamesTheFileLineAndThePresets) {
  const std::string p = write("bad_preset.yaml", "seed: 1\nnav:\n  preset: fancy\n");
  try {
    read_scenario<Scenario>(load_layered(p, {}), p);
    FAIL() << "an unknown preset was accepted";
  } catch (const ScenarioError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad_preset.yaml:3"), std::string::npos) << m;
    EXPECT_NE(m.find("fancy"), std::string::npos) << m;
    EXPECT_NE(m.find("paper, robust"), std::string::npos) << m;
  }
}

TEST(ScenarioFile, AliasesThatExpandExponentiallyAreRefusedNotWalked) {
  // ten levels of ten aliases each: 10^10 nodes once expanded, a few hundred bytes of text
  std::vector<std::string> levels = {"a0: &a0 [x, x, x, x, x, x, x, x, x, x]"};
  for (int i = 1; i <= 10; ++i) {
    std::ostringstream level;
    level << "a" << i << ": &a" << i << " [*a" << i - 1;
    for (int k = 1; k < 10; ++k) level << ", *a" << i - 1;
    level << "]";
    levels.push_back(level.str());
  }
  std::string bomb, value = "{";
  for (size_t i = 0; i < levels.size(); ++i) {
    bomb.append(levels[i]).append("\n");
    value.append(i ? ", " : "").append(levels[i]);
  }
  value.append("}");
  const std::string p = write("bomb.yaml", bomb);
  EXPECT_NE(error_of(p).find("anchors and aliases"), std::string::npos) << error_of(p);
  // the same inside one --set value
  const std::string plain = write("plain.yaml", "seed: 1\n");
  EXPECT_NE(error_of(plain, {"world.rocks=" + value}).find("anchors and aliases"),
            std::string::npos)
      << error_of(plain, {"world.rocks=" + value});
}

}  // namespace
}  // namespace roverloop::sim
