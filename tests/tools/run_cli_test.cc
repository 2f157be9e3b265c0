// `roverloop run` and `roverloop regress` end to end: the files of an episode, the exit codes,
// one clear error for bad input, and a regression that fails when an outcome differs.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "cli.h"

namespace fs = std::filesystem;
using roverloop::testing_cli::run;
using roverloop::testing_cli::slurp;

namespace {

const std::string kScenarios = std::string(ROVERLOOP_SOURCE_DIR) + "/scenarios/";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("roverloop_run_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A scenario laid over a shipped one (`base:`); the null fields drop the shipped expectation's.
std::string on_shipped(const std::string& name, const std::string& body) {
  return "base: " + kScenarios + name + ".yaml\n" + body;
}
// An `expect:` with these fields only: the shipped rate fields it does not set are nulled.
std::string expect_only(const std::string& fields) {
  std::string e = "expect: {" + fields;
  for (const std::string k : {"seeds", "baseline_seeds", "success_rate", "false_alarms_per_10m"})
    if ((", " + fields).find(", " + k + ":") == std::string::npos) e += ", " + k + ": null";
  return e + "}\n";
}

size_t lines(const fs::path& p) {
  std::ifstream in(p);
  size_t n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

TEST(RunCli, WritesTheEpisodeFilesAndExitsZeroWhateverTheOutcome) {
  const fs::path out = fresh_dir("files");
  auto [st, text] =
      run("run " + kScenarios + "open_plain.yaml --set limits.max_time_s=4 --out " + out.string());
  ASSERT_EQ(st, 0) << text;
  EXPECT_NE(text.find("outcome: timeout"), std::string::npos) << text;
  std::ifstream in(out / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["outcome"], "timeout");
  EXPECT_EQ(s["scenario"]["name"], "open_plain");
  EXPECT_EQ(s["scenario"]["hash"].get<std::string>().size(), 16u);
  EXPECT_NE(s["versions"]["gl"].get<std::string>().find("Mesa"), std::string::npos);
  const int frames = s["metrics"]["frames"];
  EXPECT_EQ(frames, 28);                                                      // 4 s at 7 fps
  EXPECT_EQ(lines(out / "trajectory.csv"), static_cast<size_t>(frames) + 1);  // + header
  EXPECT_EQ(lines(out / "perception.jsonl"), static_cast<size_t>(frames));
  const cv::Mat map = cv::imread((out / "map.png").string());
  EXPECT_EQ(map.cols, 900);
  cv::VideoCapture video((out / "overlay.mp4").string());
  ASSERT_TRUE(video.isOpened());
  EXPECT_EQ(static_cast<int>(video.get(cv::CAP_PROP_FRAME_COUNT)), frames);
}

// The runs of one world share its baked light through the user's cache (here XDG_CACHE_HOME):
// the second loads it and drives exactly as the first; --no-bake-cache bakes and keeps nothing.
TEST(RunCli, RunsOfOneWorldShareTheBakedLightThroughTheUsersCache) {
  const fs::path d = fresh_dir("bake");
  setenv("XDG_CACHE_HOME", (d / "cache").c_str(), 1);
  auto episode = [&](const std::string& name, const std::string& flags) {
    auto [st, text] = run("run " + kScenarios + "open_plain.yaml --set limits.max_time_s=1 " +
                          "--no-video -q " + flags + " --out " + (d / name).string());
    EXPECT_EQ(st, 0) << text;
    std::ifstream in(d / name / "summary.json");
    return nlohmann::json::parse(in)["timing"]["light_cached"].get<bool>();
  };
  const bool first = episode("first", "");
  const bool second = episode("second", "");
  const bool fresh = episode("fresh", "--no-bake-cache");
  unsetenv("XDG_CACHE_HOME");
  EXPECT_FALSE(first);
  EXPECT_TRUE(second);
  EXPECT_FALSE(fresh);
  EXPECT_EQ(std::distance(fs::directory_iterator(d / "cache" / "roverloop" / "bake"),
                          fs::directory_iterator()),
            1);
  const std::string trajectory = slurp(d / "first" / "trajectory.csv");
  EXPECT_FALSE(trajectory.empty());
  EXPECT_EQ(trajectory, slurp(d / "second" / "trajectory.csv"));
  EXPECT_NE(run("run " + kScenarios + "open_plain.yaml --no-bake-cache --bake-cache " +
                (d / "x").string() + " --dump-config")
                .first,
            0);
}

TEST(RunCli, BadInputIsOneClearErrorAndExitTwo) {
  const fs::path dir = fresh_dir("bad");
  {
    std::ofstream f(dir / "typo.yaml");
    f << "name: typo\ngoal: {kind: line, x_m: 2}\nnav:\n  avoid: {ttc_treshold_s: 3}\n";
  }
  auto [st, text] = run("run " + (dir / "typo.yaml").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(st, 2) << text;
  EXPECT_NE(text.find("typo.yaml:4"), std::string::npos) << text;
  EXPECT_NE(text.find("ttc_treshold_s"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir / "o"));  // nothing written for bad input
  {
    std::ofstream f(dir / "nogoal.yaml");
    f << "name: nogoal\n";
  }
  std::tie(st, text) = run("run " + (dir / "nogoal.yaml").string());
  EXPECT_EQ(st, 2) << text;
  EXPECT_NE(text.find("goal.kind is required"), std::string::npos) << text;
  std::tie(st, text) = run("run " + kScenarios + "open_plain.yaml --set nav.avoid.turn=7");
  EXPECT_EQ(st, 2) << text;
  EXPECT_NE(text.find("nav.avoid.turn"), std::string::npos) << text;
}

TEST(RunCli, DumpConfigPrintsTheResolvedScenarioWithTheOverrides) {
  auto [st, text] = run("run " + kScenarios + "rock_ahead.yaml --dump-config --set seed=5");
  ASSERT_EQ(st, 0) << text;
  EXPECT_NE(text.find("seed: 5"), std::string::npos) << text;
  EXPECT_NE(text.find("derotate:"), std::string::npos);
  EXPECT_NE(text.find("kind: line"), std::string::npos);
}

TEST(RegressCli, AnOutcomeThatDiffersFromItsExpectationFailsTheSuite) {
  const fs::path dir = fresh_dir("regress");
  fs::create_directories(dir / "suite");
  // the open plain cut to 3 s: expected to time out (passes), and expected to succeed (fails)
  auto variant = [&](const std::string& name, const std::string& expect) {
    std::ofstream(dir / "suite" / (name + ".yaml"))
        << on_shipped("open_plain", "name: " + name + "\nlimits: {max_time_s: 3}\n" +
                                        expect_only("outcome: " + expect));
  };
  variant("plain_ok", "timeout");
  variant("plain_short", "success");
  const fs::path junit = dir / "junit.xml";
  auto [st, text] = run("regress " + (dir / "suite").string() + " --jobs 2 --out " +
                        (dir / "out").string() + " --junit " + junit.string());
  EXPECT_EQ(st, 1) << text;
  EXPECT_NE(text.find("2 scenarios, 1 failed"), std::string::npos) << text;
  const std::string xml = slurp(junit);
  EXPECT_NE(xml.find("tests=\"2\" failures=\"1\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("expected success, measured timeout"), std::string::npos) << xml;
  std::ifstream j(dir / "out" / "regress.json");
  const nlohmann::json r = nlohmann::json::parse(j);
  ASSERT_EQ(r.size(), 2u);
}

TEST(RegressCli, ExactAgainstABaselineNamesTheFirstDifferingFrame) {
  const fs::path dir = fresh_dir("regress_exact");
  fs::create_directories(dir / "suite");
  std::ofstream(dir / "suite" / "plain.yaml") << on_shipped(
      "open_plain", "limits: {max_time_s: 3}\n" + expect_only("seeds: 0..1, baseline_seeds: 0..2, "
                                                              "success_rate: {min: 0}"));
  const std::string suite = "regress " + (dir / "suite").string() + " --jobs 2 --out ";
  const std::string base = (dir / "baseline.json").string();
  auto [saved, saved_text] = run(suite + (dir / "a").string() + " --save-baseline " + base);
  ASSERT_EQ(saved, 0) << saved_text;
  // the baseline ran its own, wider range; frame hashes are kept for the gate's seeds only
  const nlohmann::json b = nlohmann::json::parse(std::ifstream(base));
  const nlohmann::json& plain = b["scenarios"]["open_plain"];
  EXPECT_EQ(plain["episodes_run"], 3);
  EXPECT_TRUE(plain["episodes"]["1"].contains("frames_hash"));
  EXPECT_FALSE(plain["episodes"]["2"].contains("frames_hash"));
  auto [same, same_text] = run(suite + (dir / "b").string() + " --baseline " + base + " --exact");
  EXPECT_EQ(same, 0) << same_text;
  EXPECT_NE(same_text.find("same"), std::string::npos) << same_text;
  // a tiny change of the camera: the frames, and so the decisions, differ from some frame on
  auto [changed, changed_text] = run(suite + (dir / "c").string() + " --baseline " + base +
                                     " --exact --set camera.read_noise_grey=1.6");
  EXPECT_EQ(changed, 1) << changed_text;
  EXPECT_NE(changed_text.find("first differing frame"), std::string::npos) << changed_text;
  auto [bad, bad_text] = run(suite + (dir / "d").string() + " --exact");
  EXPECT_EQ(bad, 2) << bad_text;
}

// False alarms per distance are compared with the baseline's too: the paper's navigator turns
// away from nothing on the open plain, where the robust one does not.
TEST(RegressCli, ARiseOfFalseAlarmsAgainstTheBaselineFailsTheSuite) {
  const fs::path dir = fresh_dir("regress_false_alarms");
  fs::create_directories(dir / "suite");
  std::ofstream(dir / "suite" / "plain.yaml")
      << on_shipped("open_plain", "limits: {max_time_s: 12}\n" +
                                      expect_only("seeds: 0..1, false_alarms_per_10m: {max: 100}"));
  const std::string suite = "regress " + (dir / "suite").string() + " --jobs 2 --out ";
  const std::string base = (dir / "baseline.json").string();
  auto [saved, saved_text] = run(suite + (dir / "a").string() + " --save-baseline " + base);
  ASSERT_EQ(saved, 0) << saved_text;
  auto [rose, rose_text] =
      run(suite + (dir / "b").string() + " --baseline " + base + " --set nav.preset=paper");
  EXPECT_EQ(rose, 1) << rose_text;
  EXPECT_NE(rose_text.find("ROSE"), std::string::npos) << rose_text;
  EXPECT_NE(rose_text.find("not above the baseline's"), std::string::npos) << rose_text;
}

// The report in a real browser (Debian's headless Chromium): the page loads, shows every
// scenario with its rate, and each of its links resolves to a file.
TEST(RegressCli, TheHtmlReportLoadsInABrowserShowsEveryScenarioAndItsLinksResolve) {
  const fs::path dir = fresh_dir("regress_report");
  fs::create_directories(dir / "suite");
  for (const char* name : {"open_plain", "stop_wall"})
    std::ofstream(dir / "suite" / (std::string(name) + ".yaml"))
        << on_shipped(name, expect_only("seeds: 0..1, success_rate: {min: 0}"));
  const std::string suite =
      "regress " + (dir / "suite").string() + " --jobs 2 --set limits.max_time_s=4 --out ";
  const std::string base = (dir / "baseline.json").string();
  auto [saved, saved_text] = run(suite + (dir / "a").string() + " --save-baseline " + base);
  ASSERT_EQ(saved, 0) << saved_text;
  auto [st, text] = run(suite + (dir / "b").string() + " --baseline " + base +
                        " --videos --report " + (dir / "report").string());
  ASSERT_EQ(st, 0) << text;
  const fs::path page = dir / "report" / "index.html";
  ASSERT_TRUE(fs::exists(page)) << text;

  const std::string dom_file = (dir / "dom.html").string();
  const int browser = std::system(("timeout 120 chromium --headless --no-sandbox --disable-gpu "
                                   "--dump-dom file://" +
                                   page.string() + " > " + dom_file + " 2>/dev/null")
                                      .c_str());
  ASSERT_EQ(browser, 0) << "headless chromium (./setup.sh installs it) did not load " << page;
  const std::string dom = slurp(dom_file);
  EXPECT_NE(dom.find("<title>roverloop regress: 2 of 2 pass</title>"), std::string::npos) << dom;
  for (const char* name : {"open_plain", "stop_wall"}) {
    EXPECT_NE(dom.find("id=\"scenario-" + std::string(name) + "\""), std::string::npos) << name;
  }
  EXPECT_NE(dom.find("<svg"), std::string::npos) << "the rates are drawn";
  EXPECT_NE(dom.find("data:image/png;base64,"), std::string::npos) << "the maps are embedded";
  int links = 0;
  for (size_t at = dom.find("href=\""); at != std::string::npos; at = dom.find("href=\"", at)) {
    at += 6;
    const std::string href = dom.substr(at, dom.find('"', at) - at);
    EXPECT_TRUE(fs::exists(dir / "report" / href)) << href;
    ++links;
  }
  EXPECT_GT(links, 0) << "4 s episodes end before the goal: each has a link";
  EXPECT_NE(dom.find("overlay.mp4"), std::string::npos) << "a failing episode's video is linked";
}

TEST(RegressCli, ARateOverSeedsFailsAWeakenedNavigatorAndPassesAHarmlessChange) {
  const fs::path dir = fresh_dir("regress_rates");
  fs::create_directories(dir / "suite");
  // the wall that the rover must stop in front of: it does on every seed of 0..7
  std::ofstream(dir / "suite" / "stop_wall_rate.yaml")
      << on_shipped("stop_wall", expect_only("seeds: 0..5, success_rate: {min: 0.5}"));
  const std::string suite = "regress " + (dir / "suite").string() + " --jobs 2 --out ";
  // a harmless change: a little more read noise
  auto [ok, ok_text] =
      run(suite + (dir / "harmless").string() + " --set camera.read_noise_grey=1.6");
  EXPECT_EQ(ok, 0) << ok_text;
  EXPECT_NE(ok_text.find("success_rate >= 0.5"), std::string::npos) << ok_text;
  // avoidance and the stop switched off: the rover drives into the wall on every seed
  auto [weak, weak_text] =
      run(suite + (dir / "weak").string() +
          " --set nav.avoid.ttc_threshold_s=0 --set nav.avoid.stop_ttc_s=0.001");
  EXPECT_EQ(weak, 1) << weak_text;
  EXPECT_NE(weak_text.find("0/6 = 0.00"), std::string::npos) << weak_text;
  // --seeds cuts the range for a quick local run
  auto [quick, quick_text] = run(suite + (dir / "quick").string() + " --seeds 2");
  EXPECT_NE(quick_text.find("2 episodes"), std::string::npos) << quick_text;
}

}  // namespace
