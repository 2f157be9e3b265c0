// Bad input of every kind ends in one clear message and exit status 2 (1 is for roverloop's
// own faults); an output that cannot be written is such an error, never reported as written;
// nothing hangs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli.h"

namespace fs = std::filesystem;
using roverloop::testing_cli::run;
using roverloop::testing_cli::run_within;

namespace {

const std::string kScenarios = std::string(ROVERLOOP_SOURCE_DIR) + "/scenarios/";
const std::string kPlain = kScenarios + "open_plain.yaml";
constexpr int kBadInput = 2;
// long enough for any of these commands on a loaded machine; a hang takes forever
constexpr int kSecondsToEnd = 120;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("roverloop_bad_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A sweep file over open_plain with `extra` appended (valid as it stands).
fs::path sweep_file(const fs::path& dir, const std::string& extra) {
  return write(dir / "s.yaml", "name: small\nscenarios: [" + kPlain +
                                   "]\ngrid:\n  nav.avoid.ttc_threshold_s: [4, 6]\nseeds: 0..1\n" +
                                   extra);
}

TEST(BadInputCli, ImagesOnePixelWideOrTallReplayAndEnd) {
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(1, 50), cv::Size(50, 1), cv::Size(2, 1)}) {
    const std::string name = std::to_string(size.width) + "x" + std::to_string(size.height);
    SCOPED_TRACE(name);
    const fs::path d = fresh_dir("tiny_" + name);
    fs::create_directories(d / "in");
    for (int i = 0; i < 3; ++i) {
      cv::Mat m(size, CV_8U);
      cv::randu(m, 0, 255);
      cv::imwrite((d / "in" / (std::to_string(i) + ".png")).string(), m);
    }
    auto [st, out] = run_within(kSecondsToEnd, "replay " + (d / "in").string() +
                                                   " --no-video --out " + (d / "out").string());
    EXPECT_EQ(st, 0) << out;
    EXPECT_TRUE(fs::exists(d / "out" / "perception.jsonl"));
  }
}

TEST(BadInputCli, CommandLineErrorsExitTwoAndHelpExitsZero) {
  EXPECT_EQ(run("--help").first, 0);
  EXPECT_EQ(run("--version").first, 0);
  EXPECT_EQ(run("run --help").first, 0);
  for (const char* args : {"", "no-such-command", "run --no-such-flag", "replay --max-frames",
                           "sweep -j abc", "replay --fps x", "record --frames 1.5"}) {
    auto [st, out] = run(args);
    EXPECT_EQ(st, kBadInput) << args << "\n" << out;
  }
}

TEST(BadInputCli, AFolderGivenAsAFileExitsTwo) {
  const fs::path d = fresh_dir("folder");
  for (const std::string& args :
       {"run " + d.string(), "world " + d.string(), "sweep " + d.string() + " --plan"}) {
    auto [st, out] = run(args);
    EXPECT_EQ(st, kBadInput) << args << "\n" << out;
    EXPECT_TRUE(has(out, "is a folder")) << out;
  }
}

TEST(BadInputCli, AnImageExtensionNoWriterKnowsExitsTwo) {
  const fs::path d = fresh_dir("ext");
  auto [st, out] = run("world " + kPlain + " --map " + (d / "map.xyz").string());
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "map.xyz")) << out;
  EXPECT_FALSE(has(out, "wrote")) << out;
}

TEST(BadInputCli, SweepTimeoutMustBeAPositiveNumberOfSeconds) {
  const fs::path d = fresh_dir("timeout");
  for (const char* v : {"abc", "-1", "0", ".nan", "nan", "[1]", "1e9"}) {
    auto [st, out] =
        run("sweep " + sweep_file(d, std::string("timeout_s: ") + v + "\n").string() + " --plan");
    EXPECT_EQ(st, kBadInput) << v << "\n" << out;
    EXPECT_TRUE(has(out, "timeout_s")) << out;
    EXPECT_TRUE(has(out, "s.yaml:")) << out;  // file and line
  }
  auto [st, out] = run("sweep " + sweep_file(d, "timeout_s: 30\n").string() + " --plan");
  EXPECT_EQ(st, 0) << out;
}

TEST(BadInputCli, NumericOptionsOutOfRangeExitTwo) {
  const fs::path d = fresh_dir("options");
  const std::string spec = sweep_file(d, "").string();
  for (const std::string& args :
       {"sweep " + spec + " --plan -j -3", "sweep " + spec + " --plan --memory-limit-mb -5",
        "sweep " + spec + " --plan --memory-limit-mb nan",
        "sweep " + spec + " --out " + (d / "o").string() + " --memory-limit-mb 1",
        "record " + kPlain + " --duration -5 --out " + (d / "r").string(),
        "record " + kPlain + " --duration nan --out " + (d / "r").string(),
        "record " + kPlain + " --duration 1e9 --out " + (d / "r").string(),
        "replay --max-frames -1 --out " + (d / "p").string()}) {
    auto [st, out] = run(args);
    EXPECT_EQ(st, kBadInput) << args << "\n" << out;
  }
  EXPECT_FALSE(fs::exists(d / "r"));  // refused before anything was written
  EXPECT_FALSE(fs::exists(d / "p"));
}

TEST(BadInputCli, DuplicateKeysAndSecondDocumentsAreRefused) {
  const fs::path d = fresh_dir("yaml");
  const std::string base = "goal:\n  kind: line\n  x_m: 3\n";
  const fs::path dup = write(d / "dup.yaml", base + "seed: 1\nseed: 2\n");
  auto [st, out] = run("run " + dup.string() + " --dump-config");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "dup.yaml:5")) << out;
  EXPECT_TRUE(has(out, "'seed'")) << out;

  const fs::path nested = write(d / "nested.yaml", "goal:\n  kind: line\n  x_m: 3\n  x_m: 4\n");
  std::tie(st, out) = run("run " + nested.string() + " --dump-config");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "nested.yaml:4")) << out;

  const fs::path two = write(d / "two.yaml", base + "---\nseed: 9\n");
  std::tie(st, out) = run("run " + two.string() + " --dump-config");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "second YAML document")) << out;

  // a top level that is one scalar (a word on its own), with a --set that walks into it
  const fs::path scalar = write(d / "scalar.yaml", "# note\nexpect\n");
  std::tie(st, out) = run("run " + scalar.string() + " --set expect.seeds=0..3 --dump-config");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "scalar.yaml:2")) << out;
  EXPECT_TRUE(has(out, "top level must be a mapping")) << out;

  std::tie(st, out) = run("sweep " + sweep_file(d, "seeds: 0..3\n").string() + " --plan");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "'seeds'")) << out;
  std::tie(st, out) = run("sweep " + sweep_file(d, "---\nname: other\n").string() + " --plan");
  EXPECT_EQ(st, kBadInput) << out;
}

TEST(BadInputCli, ValueMessagesNameTheRealProblemAndPlace) {
  // a whole number too large for a seed is out of range, not "not whole"
  auto [st, out] = run("run " + kPlain + " --set seed=18446744073709551616 --dump-config");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "out of range")) << out;
  // a --set value is blamed on the --set, not on the scenario file's first line
  std::tie(st, out) = run("run " + kPlain + " --set seed=[1,2] --dump-config");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "--set")) << out;
  EXPECT_FALSE(has(out, "open_plain.yaml:1")) << out;
  // ranges in the numbers people write: 2147483647, not 2.14748e+09
  std::tie(st, out) = run("record " + kPlain + " --frames -1");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "2147483647")) << out;
  std::tie(st, out) = run("run " + kPlain + " --set seed=-3 --dump-config");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "0 .. 2147483647")) << out;
}

// Each output of `run` pointed at a full device: exit 2 naming it, and no "wrote".
TEST(BadInputCli, RunOutputsThatCannotBeWrittenAreErrors) {
  for (const char* file : {"summary.json", "perception.jsonl", "map.png", "trajectory.csv"}) {
    SCOPED_TRACE(file);
    const fs::path d = fresh_dir("full_run");
    fs::create_symlink("/dev/full", d / file);
    auto [st, out] =
        run("run " + kPlain + " --set limits.max_time_s=1 --no-video -q --out " + d.string());
    EXPECT_EQ(st, kBadInput) << out;
    EXPECT_TRUE(has(out, file)) << out;
    EXPECT_TRUE(has(out, "No space left")) << out;
    EXPECT_FALSE(has(out, "wrote")) << out;
    if (std::string(file) != "summary.json") {  // the folder says it failed, and why
      std::ifstream in(d / "summary.json");
      const nlohmann::json summary = nlohmann::json::parse(in);
      EXPECT_EQ(summary["status"], "failed");
      EXPECT_TRUE(has(summary["error"], file)) << summary.dump();
    }
  }
}

TEST(BadInputCli, RecordReplayAndExportOutputsThatCannotBeWrittenAreErrors) {
  for (const char* file : {"poses.txt", "foe_ttc.csv", "camera.yaml", "meta.json"}) {
    SCOPED_TRACE(file);
    const fs::path d = fresh_dir("full_record");
    fs::create_symlink("/dev/full", d / file);
    auto [st, out] =
        run("record " + kScenarios + "rock_ahead.yaml --frames 2 --no-video --out " + d.string());
    EXPECT_EQ(st, kBadInput) << out;
    EXPECT_TRUE(has(out, file)) << out;
  }
  {
    const fs::path d = fresh_dir("full_replay");
    fs::create_symlink("/dev/full", d / "perception.jsonl");
    auto [st, out] = run("replay --no-video --out " + d.string());
    EXPECT_EQ(st, kBadInput) << out;
    EXPECT_TRUE(has(out, "perception.jsonl")) << out;
    EXPECT_FALSE(has(out, "wrote")) << out;
  }
  for (const char* file : {"scene.obj", "scene.ply"}) {
    SCOPED_TRACE(file);
    const fs::path d = fresh_dir("full_export");
    fs::create_symlink("/dev/full", d / file);
    auto [st, out] = run("world " + kPlain + " --export " + (d / file).string());
    EXPECT_EQ(st, kBadInput) << out;
    EXPECT_TRUE(has(out, file)) << out;
    EXPECT_FALSE(has(out, "wrote")) << out;
    // no staging folder is left behind
    size_t n = 0;
    for (const auto& e : fs::directory_iterator(d)) n += e.path().filename() != file;
    EXPECT_LE(n, 1u);  // at most the OBJ's .mtl beside it
  }
}

TEST(BadInputCli, ANameThatIsNotOneFolderAndASpringTooStiffAreRefused) {
  auto [st, out] = run("run " + kPlain + " --set name=../../x --dump-config");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "cannot name an output folder")) << out;
  std::tie(st, out) = run("run " + kPlain + " --set name=.hidden --dump-config");
  EXPECT_EQ(st, kBadInput) << out;
  // at 240 Hz physics a 100 Hz spring flings the rover off at its first contact ("tipped")
  std::tie(st, out) = run("run " + kPlain + " --set rover.suspension_hz=100 --dump-config");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "rover.suspension_hz = 100 is too stiff")) << out;
  // the same spring at a physics rate that integrates it is fine
  std::tie(st, out) = run(
      "run " + kPlain + " --set rover.suspension_hz=100 --set physics.rate_hz=2000 --dump-config");
  EXPECT_EQ(st, 0) << out;
}

// A grid of 10^10 configurations is counted and refused, not built (it ran out of memory), and
// a sweep file of the wrong structure is bad input, not an internal error.
TEST(BadInputCli, AHugeOrMisshapenSweepIsRefusedBeforeItIsBuilt) {
  const fs::path d = fresh_dir("huge");
  std::string grid = "grid:\n";
  for (int a = 0; a < 10; ++a) grid += "  axis" + std::to_string(a) + ": [0,1,2,3,4,5,6,7,8,9]\n";
  write(d / "huge.yaml", "scenarios: [" + kPlain + "]\nseeds: 0..1\n" + grid);
  auto [st, out] = run_within(kSecondsToEnd, "sweep " + (d / "huge.yaml").string() + " --plan");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "configurations")) << out;
  for (const std::string& extra :
       {std::string("zip: 3\n"), std::string("zip: [[1, 2]]\n"), std::string("score: [1]\n")}) {
    std::tie(st, out) = run("sweep " + sweep_file(d, extra).string() + " --plan");
    EXPECT_EQ(st, kBadInput) << extra << out;
  }
}

// A fixed override of a swept field, or of the seed, would be replaced by each episode's own
// value without a word (an invalid one ran anyway): it is refused, naming the grid's line.
TEST(BadInputCli, AFixedOverrideOfASweptFieldOrTheSeedIsRefused) {
  const fs::path d = fresh_dir("set_axis");
  const std::string spec = sweep_file(d, "").string();
  for (const char* set : {"nav.avoid.ttc_threshold_s=-1", "nav.avoid.ttc_threshold_s=5"}) {
    auto [st, out] = run("sweep " + spec + " --plan --set " + std::string(set));
    EXPECT_EQ(st, kBadInput) << out;
    EXPECT_TRUE(has(out, "is swept (" + spec + ":4: grid)")) << out;
  }
  auto [st, out] = run("sweep " + spec + " --plan --set seed=3");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "--seeds")) << out;
  std::tie(st, out) = run("sweep " + sweep_file(d, "set: [seed=2]\n").string() + " --plan");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "s.yaml:6: set: 'seed=2'")) << out;
  // a section that holds a swept field, a zip group's field, the file's own set, a seed axis
  std::tie(st, out) =
      run("sweep " + sweep_file(d, "").string() + " --plan --set 'nav.avoid={turn: 0.5}'");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "nav.avoid.ttc_threshold_s is swept")) << out;
  const std::string zip = "zip:\n  - {nav.avoid.turn: [0.5, 1], nav.avoid.hold_frames: [3, 6]}\n";
  std::tie(st, out) =
      run("sweep " + sweep_file(d, zip).string() + " --plan --set nav.avoid.turn=1");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "is swept (" + spec + ":7: zip)")) << out;
  std::tie(st, out) =
      run("sweep " + sweep_file(d, "set: [nav.avoid.ttc_threshold_s=5]\n").string() + " --plan");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "s.yaml:6: set: 'nav.avoid.ttc_threshold_s=5'")) << out;
  std::tie(st, out) =
      run("sweep " + sweep_file(d, "set: limits.max_time_s=5\n").string() + " --plan");
  EXPECT_EQ(st, kBadInput) << out;  // one override, not the list it must be
  EXPECT_TRUE(has(out, "set is a list")) << out;
  const fs::path seed_axis = write(
      d / "seed_axis.yaml", "scenarios: [" + kPlain + "]\nseeds: 0..1\ngrid:\n  seed: [1, 2]\n");
  std::tie(st, out) = run("sweep " + seed_axis.string() + " --plan");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "seed_axis.yaml:4: the seed is not an axis")) << out;
  std::tie(st, out) =
      run("sweep " + sweep_file(d, zip).string() + " --plan --set nav.avoid.forward=0.2");
  EXPECT_EQ(st, 0) << out;  // a field nothing sweeps
}

// A grid value that does not load is told at the grid's line, not as a --set override.
TEST(BadInputCli, AGridValueThatDoesNotLoadNamesTheGridsLine) {
  const fs::path d = fresh_dir("grid_value");
  const fs::path spec = write(
      d / "g.yaml", "scenarios: [" + kPlain + "]\nseeds: 0..1\ngrid:\n  nav.avoid.bogus: [1, 2]\n");
  auto [st, out] = run("sweep " + spec.string() + " --plan");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "g.yaml:4: grid: nav.avoid.bogus: 1 does not load")) << out;
  EXPECT_FALSE(has(out, "--set")) << out;
  std::tie(st, out) =
      run("sweep " + sweep_file(d, "").string() + " --plan --set nav.avoid.bogus=1");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "--set")) << out;  // there the fixed override is at fault
  // a zip group's values are tried together, and told at the zip's line
  std::tie(st, out) = run("sweep " +
                          sweep_file(d,
                                     "zip:\n  - {nav.avoid.turn: [0.5, 7], "
                                     "nav.avoid.hold_frames: [3, 6]}\n")
                              .string() +
                          " --plan");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "s.yaml:7: zip: nav.avoid.turn: 7, nav.avoid.hold_frames: 6 does not load"))
      << out;
}

TEST(BadInputCli, AMisspeltCommandIsNamedWithTheCommands) {
  auto [st, out] = run("swep x.yaml");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "'swep' is not a command")) << out;
  EXPECT_TRUE(has(out, "sweep")) << out;
  std::tie(st, out) = run("sweep " + (fresh_dir("nospec") / "none.yaml").string() + " --plan");
  EXPECT_EQ(st, kBadInput) << out;
  EXPECT_TRUE(has(out, "no such sweep file")) << out;
}

// regress checks its numbers and the places of its reports before it runs any episode.
TEST(BadInputCli, RegressRefusesBadNumbersAndUnwritableReportsBeforeRunning) {
  const fs::path d = fresh_dir("regress");
  fs::create_directories(d / "suite");
  write(d / "suite" / "short.yaml", "base: " + kPlain +
                                        "\nname: short\nlimits: {max_time_s: 1}\n"
                                        "expect: {seeds: 0..0, success_rate: {min: 0}}\n");
  write(d / "afile", "not a folder");
  const std::string base =
      "regress " + (d / "suite").string() + " --seeds 1 --out " + (d / "out").string();
  for (const std::string& bad :
       {std::string(" -j -1"), std::string(" -j 5000"), std::string(" --timeout 0"),
        std::string(" --timeout -5"), " --junit " + (d / "afile" / "j.xml").string(),
        " --report " + (d / "afile" / "r").string(),
        " --save-baseline " + (d / "afile" / "b.json").string()}) {
    auto [st, out] = run_within(kSecondsToEnd, base + bad);
    EXPECT_EQ(st, kBadInput) << bad << "\n" << out;
    EXPECT_FALSE(has(out, "[1/1]")) << bad << "\n" << out;  // no episode ran
  }
  auto [st, out] = run_within(kSecondsToEnd, base + " --junit /dev/null");  // written in place
  EXPECT_EQ(st, 0) << out;
}

}  // namespace
