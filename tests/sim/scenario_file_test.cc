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

std::string layered_error(const std::string& path) {
  try {
    read_layered<WorldScenario>(path, {});
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioFile, AFileLaysItselfOverItsBaseLikeOverrides) {
  std::filesystem::create_directories(testing::TempDir() + "/common");
  write("common/field.yaml",
        "seed: 3\nworld:\n  rocks: {k: 0.1, d_min_m: 0.2}\nrover: {mass_kg: 9}\n");
  const std::string p =
      write("on_base.yaml", "base: common/field.yaml\nworld:\n  rocks: {k: 0.16}\n");
  const WorldScenario s = read_layered<WorldScenario>(p, {"rover.mass_kg=7"});
  EXPECT_EQ(s.seed, 3);                          // from the base
  EXPECT_DOUBLE_EQ(s.world.rocks.k, 0.16);       // the file over the base
  EXPECT_DOUBLE_EQ(s.world.rocks.d_min_m, 0.2);  // a mapping merges key by key
  EXPECT_DOUBLE_EQ(s.rover.mass_kg, 7.0);        // --set over both
  // a null removes what the base set: back to the documented default
  const std::string unset =
      write("unset.yaml", "base: common/field.yaml\nrover: {mass_kg: null}\n");
  EXPECT_DOUBLE_EQ(read_layered<WorldScenario>(unset, {}).rover.mass_kg, RoverParams{}.mass_kg);
  // a base of a base, relative to each file's own folder
  const std::string q = write("common/two.yaml", "base: field.yaml\nseed: 5\n");
  const std::string r = write("on_two.yaml", "base: common/two.yaml\n");
  EXPECT_EQ(read_layered<WorldScenario>(r, {}).seed, 5);
  EXPECT_DOUBLE_EQ(read_layered<WorldScenario>(q, {}).world.rocks.k, 0.1);
  // an error in a base names the base's file and line, not the file that uses it
  write("common/bad.yaml", "seed: 1\nworld:\n  rocks: {k: 7}\n");
  const std::string uses_bad = write("uses_bad.yaml", "base: common/bad.yaml\n");
  EXPECT_NE(layered_error(uses_bad).find("common/bad.yaml:3: world.rocks.k = 7 is out of range"),
            std::string::npos)
      << layered_error(uses_bad);
  // a missing base, a loop and a non-scalar base are one clear error each
  const std::string missing = write("missing.yaml", "seed: 1\nbase: nowhere.yaml\n");
  EXPECT_NE(layered_error(missing).find(missing + ":2: base nowhere.yaml: no such file"),
            std::string::npos)
      << layered_error(missing);
  write("loop_a.yaml", "base: loop_b.yaml\n");
  const std::string loop = write("loop_b.yaml", "base: loop_a.yaml\n");
  EXPECT_NE(layered_error(loop).find("is its own base"), std::string::npos) << layered_error(loop);
  // a name the system refuses (longer than NAME_MAX) is the scenario's error, not a crash
  const std::string too_long = write("too_long.yaml", "base: " + std::string(300, 'a') + "\n");
  EXPECT_NE(layered_error(too_long).find(too_long + ":1: cannot look at "), std::string::npos)
      << layered_error(too_long);
  EXPECT_NE(layered_error(too_long).find("File name too long"), std::string::npos);
  EXPECT_NE(layered_error(std::string(300, 'b')).find("cannot look at bbb"), std::string::npos);
  const std::string list = write("list.yaml", "base: [a.yaml, b.yaml]\n");
  EXPECT_NE(layered_error(list).find("base must be one file name"), std::string::npos);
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

// The YAML parser never returns on a ',' that starts a value outside [ ] and { } (a fuzzer
// finding); such a comma is one clear error by line, and commas elsewhere are left alone.
TEST(ScenarioFile, AStrayCommaIsAnErrorNotAParserThatNeverReturns) {
  for (const std::string& text :
       {std::string(","), std::string("- a\n,\n"), std::string("# c\n,"), std::string("---\n,"),
        std::string(",  r\xff\xff\xff\x01\xe2\n%  rocks: {ranlo ")}) {
    const std::string p = write("comma.yaml", text);
    EXPECT_NE(error_of(p).find("cannot start a value"), std::string::npos) << text;
  }
  EXPECT_EQ(error_of(write("comma_line.yaml", "seed: 1\n  ,\n")).find(testing::TempDir()), 0u);
  EXPECT_NE(error_of(write("comma_line.yaml", "seed: 1\n  ,\n")).find("comma_line.yaml:2:"),
            std::string::npos);
  const std::string ok =
      write("commas.yaml",
            "# a comment, with a comma\nname: 'a, b'\nworld:\n  rocks:\n    explicit:\n"
            "      - {x_m: 1, y_m: 2}\n      - {x_m: 3,\n         y_m: 4}\n");
  EXPECT_EQ(error_of(ok), "");
  const WorldScenario s = read_scenario<WorldScenario>(load_layered(ok, {}), ok);
  EXPECT_EQ(s.name, "a, b");
  EXPECT_EQ(s.world.rocks.explicit_rocks.size(), 2u);
  EXPECT_EQ(error_of(write("plain.yaml", "name: a,b\n")), "");
  EXPECT_EQ(error_of(write("dq.yaml", "name: \"x\\\", y\"\n")), "");
}

// A ',' right after a tag or an anchor where a value starts sends the YAML parser into the same
// endless loop (a fuzzer finding: "!5,e5,"), one empty document a turn, each kept, until the
// process runs out of memory: it is one clear error by line too. Tags and anchors elsewhere, and
// a verbatim tag with a comma in it, are left alone; a second document is still named at '---'.
TEST(ScenarioFile, ACommaAfterATagOrAnchorIsAnErrorNotAParserThatNeverReturns) {
  for (const std::string& text :
       {std::string("!5,e5,"), std::string("!t,"), std::string("! ,"), std::string("!!str,"),
        std::string("&a,b"), std::string("!t &a ,"), std::string("!t\n,"), std::string("--- !t,"),
        std::string("seed: 1\n--- &a,")}) {
    const std::string p = write("tag_comma.yaml", text);
    EXPECT_NE(error_of(p).find("cannot start a value"), std::string::npos) << text;
  }
  EXPECT_NE(
      error_of(write("tag_comma_line.yaml", "seed: 1\n--- &a,\n")).find("tag_comma_line.yaml:2:"),
      std::string::npos);
  const std::string ok = write("tags.yaml",
                               "name: !<tag:yaml.org,2002:str> a\nseed: &s 3\nworld:\n  rocks: "
                               "!!map {k: 0.1}\n");
  EXPECT_EQ(error_of(ok), "");
  const WorldScenario s = read_scenario<WorldScenario>(load_layered(ok, {}), ok);
  EXPECT_EQ(s.name, "a");
  EXPECT_EQ(s.seed, 3);
  EXPECT_DOUBLE_EQ(s.world.rocks.k, 0.1);
  const std::string two = write("two_docs.yaml", "seed: 1\n---\nseed: 2\n");
  EXPECT_NE(error_of(two).find("two_docs.yaml:2: a second YAML document"), std::string::npos)
      << error_of(two);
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

// A mapping that holds itself (an alias inside its own anchor) is a tree without end: refused
// with the file and the line, not walked until the stack overflows.
TEST(ScenarioFile, AnAliasInsideItsOwnAnchorIsRefusedNotWalked) {
  const std::string p = write("loop.yaml", " &0\nt: *0\nseed: 1\n");
  const std::string e = error_of(p);
  EXPECT_NE(e.find("loop.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("an alias inside its own anchor"), std::string::npos) << e;
  const std::string plain = write("plain_loop.yaml", "seed: 1\n");
  EXPECT_NE(error_of(plain, {"world.rocks=&r {a: *r}"}).find("an alias inside its own anchor"),
            std::string::npos)
      << error_of(plain, {"world.rocks=&r {a: *r}"});
}

}  // namespace
}  // namespace roverloop::sim
