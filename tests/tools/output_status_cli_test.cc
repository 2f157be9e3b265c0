// Output folders say how they ended in one field (summary.json or meta.json "status"):
// SIGINT and SIGTERM finish the frame under way and write every file; a reused folder holds
// only what the new run, recording or render wrote, and one of another command is refused; a
// replay that fails leaves no half log.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "cli.h"

namespace fs = std::filesystem;
using roverloop::testing_cli::run;

namespace {

const std::string kScenarios = std::string(ROVERLOOP_SOURCE_DIR) + "/scenarios/";
constexpr int kFramesBeforeTheSignal = 3;
constexpr int kPollMs = 50, kPatienceMs = 120000;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("roverloop_status_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

size_t lines(const fs::path& p) {
  std::ifstream in(p);
  size_t n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

size_t entries(const fs::path& d) {
  return static_cast<size_t>(std::distance(fs::directory_iterator(d), fs::directory_iterator()));
}

// Starts roverloop with `args`, waits until `ready()` or the patience runs out, sends `sig`,
// and returns the exit status (-1 when a signal ended it).
int signal_when(const std::vector<std::string>& args, const std::function<bool()>& ready, int sig) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>(ROVERLOOP_BINARY)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execv(ROVERLOOP_BINARY, argv.data());
    _exit(127);
  }
  for (int waited = 0; waited < kPatienceMs && !ready(); waited += kPollMs)
    std::this_thread::sleep_for(std::chrono::milliseconds(kPollMs));
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(OutputStatusCli, RecordStoppedBySigtermWritesAWholeSequenceMarkedInterrupted) {
  const fs::path d = fresh_dir("record_term");
  const int st = signal_when(
      {"record", kScenarios + "rock_ahead.yaml", "--out", d.string()},
      [&] { return fs::exists(d / "frames") && entries(d / "frames") >= kFramesBeforeTheSignal; },
      SIGTERM);
  EXPECT_EQ(st, 128 + SIGTERM);
  const nlohmann::json meta = read_json(d / "meta.json");
  EXPECT_EQ(meta["status"], "interrupted");
  const size_t frames = meta["frames"];
  EXPECT_GE(frames, static_cast<size_t>(kFramesBeforeTheSignal));
  EXPECT_EQ(entries(d / "frames"), frames);
  EXPECT_EQ(lines(d / "poses.txt"), frames + 1);       // + header
  EXPECT_EQ(lines(d / "trajectory.csv"), frames + 1);  // + header
  EXPECT_TRUE(fs::exists(d / "camera.yaml"));
  cv::VideoCapture video((d / "video.mp4").string());  // closed properly: it opens and counts
  ASSERT_TRUE(video.isOpened());
  EXPECT_EQ(static_cast<size_t>(video.get(cv::CAP_PROP_FRAME_COUNT)), frames);
}

TEST(OutputStatusCli, RunStoppedBySigintMarksItsSummaryInterrupted) {
  const fs::path d = fresh_dir("run_int");
  const int st = signal_when(
      {"run", kScenarios + "open_plain.yaml", "-q", "--out", d.string()},
      [&] {
        return fs::exists(d / "perception.jsonl") ||  // (only its temporary name while running)
               entries(d) > 0;
      },
      SIGINT);
  EXPECT_EQ(st, 128 + SIGINT);
  const nlohmann::json s = read_json(d / "summary.json");
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_EQ(s["outcome"], "interrupted");
  const size_t frames = s["metrics"]["frames"];
  EXPECT_EQ(lines(d / "perception.jsonl"), frames);
  EXPECT_EQ(lines(d / "trajectory.csv"), frames + 1);
}

TEST(OutputStatusCli, AReusedFolderHoldsOnlyWhatTheNewRunWrote) {
  const fs::path d = fresh_dir("reuse");
  std::ofstream(d / "summary.json") << "{\"status\": \"complete\", \"old\": true}\n";
  std::ofstream(d / "overlay.mp4") << "an old video";
  std::ofstream(d / "notes.txt") << "the user's own file";
  auto [st, out] = run("run " + kScenarios + "open_plain.yaml --set limits.max_time_s=1 " +
                       "--no-video -q --out " + d.string());
  ASSERT_EQ(st, 0) << out;
  EXPECT_FALSE(fs::exists(d / "overlay.mp4"));
  EXPECT_TRUE(fs::exists(d / "notes.txt"));
  const nlohmann::json s = read_json(d / "summary.json");
  EXPECT_EQ(s["status"], "complete");
  EXPECT_FALSE(s.contains("old"));

  const fs::path r = fresh_dir("reuse_record");
  fs::create_directories(r / "frames");
  fs::create_directories(r / "seq_0002");
  std::ofstream(r / "frames" / "000261.png") << "old";
  std::tie(st, out) =
      run("record " + kScenarios + "rock_ahead.yaml --frames 2 --no-video --out " + r.string());
  ASSERT_EQ(st, 0) << out;
  EXPECT_EQ(entries(r / "frames"), 2u);
  EXPECT_FALSE(fs::exists(r / "seq_0002"));
  EXPECT_EQ(read_json(r / "meta.json")["status"], "complete");

  // a render of fewer frames into the folder of an earlier one keeps none of its frames
  const fs::path v = fresh_dir("reuse_render");
  for (const int frames : {2, 1}) {
    std::tie(st, out) = run("render " + kScenarios + "rock_ahead.yaml --frames " +
                            std::to_string(frames) + " --out " + v.string());
    ASSERT_EQ(st, 0) << out;
  }
  EXPECT_EQ(entries(v / "rgb"), 1u);
  EXPECT_EQ(entries(v / "flow"), 0u);  // the first frame has no flow; the old second one went
}

// A folder that holds another command's results is refused, not mixed into: a run's files beside
// a recording's meta.json (which would still call it complete), or a recording into a run's.
TEST(OutputStatusCli, AFolderOfAnotherCommandIsRefusedAndKeptWhole) {
  const fs::path d = fresh_dir("other");
  std::ofstream(d / "meta.json") << "{\"status\": \"complete\"}\n";
  std::ofstream(d / "trajectory.csv") << "the recording's\n";
  auto [st, out] = run("run " + kScenarios + "open_plain.yaml --set limits.max_time_s=1 " +
                       "--no-video -q --out " + d.string());
  EXPECT_EQ(st, 2) << out;
  EXPECT_NE(out.find("holds a recording (meta.json)"), std::string::npos) << out;
  EXPECT_EQ(roverloop::testing_cli::slurp(d / "trajectory.csv"), "the recording's\n");
  for (const char* command : {"render", "replay"}) {
    std::tie(st, out) = run(std::string(command) + " --out " + d.string());
    EXPECT_EQ(st, 2) << command << "\n" << out;
  }

  const fs::path e = fresh_dir("other_run");
  std::ofstream(e / "summary.json") << "{\"status\": \"complete\"}\n";
  std::tie(st, out) =
      run("record " + kScenarios + "rock_ahead.yaml --frames 1 --no-video --out " + e.string());
  EXPECT_EQ(st, 2) << out;
  EXPECT_NE(out.find("holds an episode's results (summary.json)"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(e / "frames"));

  // a bake cache the user names must be a folder that can be written
  std::ofstream(e / "afile") << "x";
  std::tie(st, out) =
      run("run " + kScenarios + "open_plain.yaml --set limits.max_time_s=1 " +
          "--no-video -q --out " + (e / "o").string() + " --bake-cache " + (e / "afile").string());
  EXPECT_EQ(st, 2) << out;
  EXPECT_NE(out.find("afile"), std::string::npos) << out;
}

TEST(OutputStatusCli, AReplayThatFailsOnItsThirdImageLeavesNoLog) {
  const fs::path d = fresh_dir("replay_fail");
  fs::create_directories(d / "in");
  for (int i = 0; i < 3; ++i)
    cv::imwrite((d / "in" / ("img_" + std::to_string(i) + ".png")).string(),
                cv::Mat(i < 2 ? 60 : 30, 80, CV_8U, cv::Scalar(40 * i)));
  auto [st, out] =
      run("replay " + (d / "in").string() + " --no-video --out " + (d / "out").string());
  EXPECT_EQ(st, 2) << out;
  EXPECT_TRUE(out.find("img_2.png") != std::string::npos) << out;
  EXPECT_FALSE(fs::exists(d / "out" / "perception.jsonl"));
  EXPECT_EQ(entries(d / "out"), 0u);  // no temporary file either
}

}  // namespace
