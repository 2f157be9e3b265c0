// End-to-end tests of `roverloop replay`: outputs on good input, one clear error on bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "cli.h"
#include "tools/synthetic.h"

namespace fs = std::filesystem;

namespace {

struct CliRun {
  int status = -1;
  std::string output;  // stdout and stderr
};

CliRun run(const std::string& args) {
  auto [status, output] = roverloop::testing_cli::run(args);
  return {status, output};
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("roverloop_replay_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<nlohmann::json> read_jsonl(const fs::path& p) {
  std::vector<nlohmann::json> v;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) v.push_back(nlohmann::json::parse(line));
  return v;
}

fs::path write_sequence(const std::string& name, int frames) {
  const fs::path d = fresh_dir(name);
  roverloop::synth::Scene s;
  s.planes.push_back({3.0, {}, 120.0, 4});
  const roverloop::synth::SceneRenderer r(s);
  for (int i = 0; i < frames; ++i) {
    char f[32];
    std::snprintf(f, sizeof f, "img_%03d.png", i);
    cv::imwrite((d / f).string(), r.render(i));
  }
  return d;
}

TEST(ReplayCli, HelpListsTheSubcommandsAndDefaults) {
  const CliRun top = run("--help");
  EXPECT_EQ(top.status, 0);
  EXPECT_NE(top.output.find("replay"), std::string::npos);
  const CliRun sub = run("replay --help");
  EXPECT_EQ(sub.status, 0);
  EXPECT_NE(sub.output.find("--fps FLOAT=7"), std::string::npos) << sub.output;
}

TEST(ReplayCli, SyntheticSequenceWritesLogVideoAndSummary) {
  const fs::path out = fresh_dir("synthetic");
  const CliRun r = run("replay --out " + out.string() + " --frames-png");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("avoidance manoeuvres: "), std::string::npos) << r.output;
  const auto log = read_jsonl(out / "perception.jsonl");
  ASSERT_EQ(log.size(), 40u);
  for (const char* key : {"frame", "t_s", "corners", "flow", "clusters", "foe", "decision"})
    EXPECT_TRUE(log[5].contains(key)) << key;
  EXPECT_TRUE(log[5]["foe"].contains("residual"));
  EXPECT_EQ(log[5]["flow"][0].size(), 4u);
  EXPECT_EQ(log.back()["decision"]["behaviour"], "avoid");
  EXPECT_GT(fs::file_size(out / "overlay.mp4"), 10000u);
  EXPECT_TRUE(fs::exists(out / "overlay" / "000039.png"));
}

TEST(ReplayCli, FolderOfImagesWithATarget) {
  const fs::path seq = write_sequence("folder_in", 8);
  const fs::path out = fresh_dir("folder_out");
  const CliRun r =
      run("replay " + seq.string() + " --target 200,150 --fps 10 --no-video --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto log = read_jsonl(out / "perception.jsonl");
  ASSERT_EQ(log.size(), 8u);
  EXPECT_DOUBLE_EQ(log[3]["t_s"].get<double>(), 0.3);
  EXPECT_TRUE(log[7]["target"]["tracked"].get<bool>());
  EXPECT_EQ(log[7]["decision"]["behaviour"], "track");
  EXPECT_FALSE(fs::exists(out / "overlay.mp4"));
}

TEST(ReplayCli, TwoImages) {
  const fs::path seq = write_sequence("two_in", 2);
  const fs::path out = fresh_dir("two_out");
  const CliRun r = run("replay " + (seq / "img_000.png").string() + " " +
                       (seq / "img_001.png").string() + " --no-video --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto log = read_jsonl(out / "perception.jsonl");
  ASSERT_EQ(log.size(), 2u);
  EXPECT_GT(log[1]["flow"].size(), 50u);
}

void expect_error(const std::string& args, const std::string& needle) {
  const CliRun r = run(args);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
  EXPECT_NE(r.output.find("error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(needle), std::string::npos) << "wanted '" << needle << "' in:\n"
                                                      << r.output;
  // one line of error, nothing else but the input line that may precede it
  int other = 0;
  std::istringstream lines(r.output);
  for (std::string l; std::getline(lines, l);) other += l.rfind("input: ", 0) != 0;
  EXPECT_EQ(other, 1) << "one line:\n" << r.output;
}

TEST(ReplayCli, BadInputGetsOneClearMessage) {
  const fs::path out = fresh_dir("errors_out");
  const std::string o = " --out " + out.string();
  expect_error("replay /nonexistent/clip.mp4" + o, "/nonexistent/clip.mp4: no such file");

  const fs::path bad = fresh_dir("errors_in");
  std::ofstream(bad / "clip.mp4") << "this is not a video";
  expect_error("replay " + (bad / "clip.mp4").string() + o, "cannot open this video");

  const fs::path empty = fresh_dir("errors_empty");
  expect_error("replay " + empty.string() + o, "holds no images");

  const fs::path mixed = write_sequence("errors_mixed", 3);
  cv::imwrite((mixed / "img_999.png").string(), cv::Mat(50, 60, CV_8U, cv::Scalar(3)));
  expect_error("replay " + mixed.string() + " --no-video" + o, "must have one size");

  const fs::path seq = write_sequence("errors_seq", 2);
  expect_error("replay " + seq.string() + " --target 400,10" + o, "outside the 352x280 image");
  expect_error("replay " + (seq / "img_000.png").string() + o, "one image is not a sequence");
  std::ofstream(bad / "junk.png") << "not a png";
  expect_error("replay " + (bad / "junk.png").string() + " " + (seq / "img_000.png").string() + o,
               "cannot read this image");
  expect_error("replay " + seq.string() + " --fps 0" + o, "--fps must be greater than 0");
  // a file that OpenCV would hand to its DICOM decoder, which aborts on it: refused by its bytes
  fs::copy_file(
      std::string(ROVERLOOP_SOURCE_DIR) + "/tests/fuzz/regressions/fuzz_frames/dicom-decoder-abort",
      bad / "dicom.png", fs::copy_options::overwrite_existing);
  expect_error("replay " + (bad / "dicom.png").string() + " " + (seq / "img_000.png").string() + o,
               "it carries DICOM's signature");
  // one that starts as a PNM but carries DICOM's signature, which cv::imread checks first
  fs::copy_file(std::string(ROVERLOOP_SOURCE_DIR) +
                    "/tests/fuzz/regressions/fuzz_frames/dicom-signature-behind-a-pnm-header",
                bad / "dicom.pgm", fs::copy_options::overwrite_existing);
  expect_error("replay " + (bad / "dicom.pgm").string() + " " + (seq / "img_000.png").string() + o,
               "it carries DICOM's signature");
}

// A replay that fails on its third image leaves no log and no video that could pass for whole.
TEST(ReplayCli, AFailureHalfwayLeavesNoOutputThatLooksWhole) {
  const fs::path seq = write_sequence("halfway_in", 5);
  std::ofstream(seq / "img_002.png", std::ios::trunc) << "not a png";
  const fs::path out = fresh_dir("halfway_out");
  const CliRun r = run("replay " + seq.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("img_002.png: cannot read this image"), std::string::npos) << r.output;
  for (const auto& e : fs::directory_iterator(out)) ADD_FAILURE() << "left behind: " << e.path();
}

}  // namespace

// The navigator's parameters, the camera and the gyro of a real log come from the command line.
TEST(ReplayCli, NavigatorParametersCameraAndGyroComeFromTheCommandLine) {
  const fs::path d = fresh_dir("params");
  const std::string base = "replay --no-video --out ";
  // nav.* overrides on the paper's values
  CliRun r = run(base + (d / "few").string() + " --set nav.corners.max_corners=12");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const auto& j : read_jsonl(d / "few" / "perception.jsonl"))
    EXPECT_LE(j["corners"].size(), 12u);
  // a scenario's nav section
  r = run(base + (d / "robust").string() + " --scenario " + ROVERLOOP_SOURCE_DIR +
          "/scenarios/rock_ahead.yaml");
  ASSERT_EQ(r.status, 0) << r.output;
  // a gyro turning the camera: de-rotation changes what the navigator measures
  {
    std::ofstream g(d / "gyro.csv");
    g << "t_s,wx_radps,wy_radps,wz_radps\n";
    for (int i = 0; i <= 200; ++i) g << 0.05 * i << ",0,0.2,0\n";
  }
  const std::string derotate = " --set nav.derotate.enabled=true";
  ASSERT_EQ(run(base + (d / "still").string() + derotate).status, 0);
  r = run(base + (d / "turning").string() + derotate + " --gyro " + (d / "gyro.csv").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto still = read_jsonl(d / "still" / "perception.jsonl");
  const auto turning = read_jsonl(d / "turning" / "perception.jsonl");
  ASSERT_EQ(still.size(), turning.size());
  EXPECT_EQ(still[0], turning[0]);  // no gyro rate on the first frame
  EXPECT_NE(still[5], turning[5]);
  // the camera's intrinsics in record's camera.yaml format
  {
    cv::FileStorage cam((d / "camera.yaml").string(), cv::FileStorage::WRITE);
    cam << "image_width" << 352 << "image_height" << 280;
    cam << "camera_matrix" << (cv::Mat_<double>(3, 3) << 300, 0, 176, 0, 300, 140, 0, 0, 1);
  }
  r = run(base + (d / "camera").string() + " --camera " + (d / "camera.yaml").string());
  ASSERT_EQ(r.status, 0) << r.output;
}

TEST(ReplayCli, BadParametersAndSensorFilesAreOneClearError) {
  const fs::path d = fresh_dir("params_bad");
  const std::string o = " --no-video --out " + (d / "out").string();
  expect_error("replay --set world.terrain.size_m=5" + o, "takes nav.* only");
  expect_error("replay --set nav.corners.max_corners=0" + o, "out of range");
  expect_error("replay --set nav.corners.maxcorners=3" + o, "unknown key 'nav.corners.maxcorners'");
  expect_error("replay --set nav.perception=oracle" + o, "no ground truth to feed an oracle");
  expect_error("replay --gyro " + (d / "none.csv").string() + o, "no such gyro file");
  std::ofstream(d / "header.csv") << "t,wx,wy,wz\n0,0,0,0\n";
  expect_error("replay --gyro " + (d / "header.csv").string() + o, "header.csv:1: the header");
  std::ofstream(d / "row.csv") << "t_s,wx_radps,wy_radps,wz_radps\n0,0,0,0\n0.1,x,0,0\n";
  expect_error("replay --gyro " + (d / "row.csv").string() + o, "row.csv:3:");
  std::ofstream(d / "order.csv") << "t_s,wx_radps,wy_radps,wz_radps\n0.2,0,0,0\n0.1,0,0,0\n";
  expect_error("replay --gyro " + (d / "order.csv").string() + o, "must be later");
  expect_error("replay --camera " + (d / "none.yaml").string() + o, "no such camera file");
  {
    cv::FileStorage cam((d / "small.yaml").string(), cv::FileStorage::WRITE);
    cam << "image_width" << 64 << "image_height" << 48;
    cam << "camera_matrix" << cv::Mat::eye(3, 3, CV_64F);
  }
  expect_error("replay --camera " + (d / "small.yaml").string() + o, "but the images are 352x280");
  std::ofstream(d / "junk.yaml") << "image_width: [unclosed\n";
  expect_error("replay --camera " + (d / "junk.yaml").string() + o, "junk.yaml:");
}
