// `roverloop record` end to end: every file reads back with OpenCV (and the video with ffprobe),
// the ground-truth flow agrees with OpenCV's dense flow and the navigator's LK on the rendered
// frames, and depth + poses reproject where the flow says.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <sstream>

#include "cli.h"
#include "nav/navigator.h"

namespace fs = std::filesystem;
using roverloop::testing_cli::run;
using roverloop::testing_cli::slurp;

namespace {

const std::string kScenarios = std::string(ROVERLOOP_SOURCE_DIR) + "/scenarios/";
constexpr int kFrames = 8;

std::string name(int i, const char* ext) {
  char b[32];
  std::snprintf(b, sizeof b, "%06d.%s", i, ext);
  return b;
}

// One short sequence shared by the tests of this process (CTest runs each test in its own
// process, possibly at the same time: the folder is per process).
const fs::path& sequence() {
  static const fs::path dir = [] {
    const fs::path d =
        fs::path(testing::TempDir()) / ("roverloop_record_seq_" + std::to_string(getpid()));
    fs::remove_all(d);
    auto [st, out] = run("record " + kScenarios + "rock_ahead.yaml --npy --frames " +
                         std::to_string(kFrames) + " --out " + d.string() +
                         " --set camera.read_noise_grey=0 --set camera.electrons_per_grey=0");
    EXPECT_EQ(st, 0) << out;
    return d;
  }();
  return dir;
}

struct Pose {
  double t;
  Eigen::Isometry3d X_WC;
};
std::vector<Pose> read_poses(const fs::path& p) {
  std::vector<Pose> v;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double t, x, y, z, qx, qy, qz, qw;
    s >> t >> x >> y >> z >> qx >> qy >> qz >> qw;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    X.translation() = Eigen::Vector3d(x, y, z);
    v.push_back({t, X});
  }
  return v;
}

TEST(RecordCli, EveryFileReadsBackInItsStandardFormat) {
  const fs::path& d = sequence();
  for (int i = 0; i < kFrames; ++i) {
    const cv::Mat rgb = cv::imread((d / "frames" / name(i, "png")).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(rgb.type(), CV_8UC3) << i;
    EXPECT_EQ(rgb.size(), cv::Size(352, 280));
    EXPECT_EQ(cv::imread((d / "depth" / name(i, "png")).string(), cv::IMREAD_UNCHANGED).type(),
              CV_16U);
    EXPECT_EQ(cv::imread((d / "instances" / name(i, "png")).string(), cv::IMREAD_UNCHANGED).type(),
              CV_16U);
    EXPECT_EQ(fs::file_size(d / "depth_npy" / name(i, "npy")), 128u + 352 * 280 * 4);
    if (i == 0) continue;
    const cv::Mat flow = cv::readOpticalFlow((d / "flow" / name(i, "flo")).string());
    ASSERT_EQ(flow.type(), CV_32FC2) << i;
    EXPECT_EQ(flow.size(), cv::Size(352, 280));
    const cv::Mat valid =
        cv::imread((d / "flow_valid" / name(i, "png")).string(), cv::IMREAD_UNCHANGED);
    EXPECT_GT(cv::countNonZero(valid), 352 * 280 / 2);
  }
  EXPECT_FALSE(fs::exists(d / "flow" / name(0, "flo")));  // no flow into the first frame
  cv::FileStorage fsr((d / "camera.yaml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(fsr.isOpened());
  cv::Mat K, dist;
  fsr["camera_matrix"] >> K;
  fsr["distortion_coefficients"] >> dist;
  EXPECT_NEAR(K.at<double>(0, 0), 377.5, 0.5);
  EXPECT_EQ(dist.total(), 5u);
  EXPECT_EQ(static_cast<int>(fsr["image_width"]), 352);
  EXPECT_EQ(read_poses(d / "poses.txt").size(), static_cast<size_t>(kFrames));
  std::ifstream m(d / "meta.json");
  const nlohmann::json meta = nlohmann::json::parse(m);
  EXPECT_EQ(meta["frames"], kFrames);
  EXPECT_NE(meta["conventions"]["flow"].get<std::string>().find("minus"), std::string::npos);
  EXPECT_NE(meta["scenario"].get<std::string>().find("rock_ahead"), std::string::npos);
  // ffprobe counts the video's frames
  auto [st, out] =
      roverloop::testing_cli::run("--version");  // the binary runs; ffprobe is a separate program
  ASSERT_EQ(st, 0);
  FILE* p = popen(("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                   "stream=nb_read_frames -of csv=p=0 " +
                   (d / "video.mp4").string() + " 2>&1")
                      .c_str(),
                  "r");
  char buf[64] = {};
  ASSERT_NE(fgets(buf, sizeof buf, p), nullptr);
  pclose(p);
  EXPECT_EQ(std::atoi(buf), kFrames) << buf;
}

TEST(RecordCli, GroundTruthFlowAgreesWithOpenCvDenseFlowAndTheNavigatorsLk) {
  const fs::path& d = sequence();
  auto dis = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_MEDIUM);
  roverloop::nav::Navigator nav{roverloop::nav::NavParams{}};  // plain LK, no de-rotation
  std::vector<double> lk_err;
  cv::Mat prev;
  for (int i = 0; i < kFrames; ++i) {
    cv::Mat gray = cv::imread((d / "frames" / name(i, "png")).string(), cv::IMREAD_GRAYSCALE);
    const auto& dec = nav.step({gray, i / 7.0, std::nullopt, std::nullopt, std::nullopt});
    if (i == 0) {
      prev = gray;
      continue;
    }
    const cv::Mat truth = cv::readOpticalFlow((d / "flow" / name(i, "flo")).string());
    const cv::Mat valid =
        cv::imread((d / "flow_valid" / name(i, "png")).string(), cv::IMREAD_UNCHANGED);
    cv::Mat est;
    dis->calc(prev, gray, est);
    cv::Mat gx, gy, mag;
    cv::Sobel(prev, gx, CV_32F, 1, 0);
    cv::Sobel(prev, gy, CV_32F, 0, 1);
    cv::magnitude(gx, gy, mag);
    std::vector<double> epe;
    for (int v = 8; v < truth.rows - 8; ++v)
      for (int u = 8; u < truth.cols - 8; ++u)
        if (valid.at<uint8_t>(v, u) && mag.at<float>(v, u) > 40)
          epe.push_back(cv::norm(est.at<cv::Vec2f>(v, u) - truth.at<cv::Vec2f>(v, u)));
    ASSERT_GT(epe.size(), 1000u) << "textured valid pixels in frame " << i;
    std::nth_element(epe.begin(), epe.begin() + static_cast<long>(epe.size() / 2), epe.end());
    EXPECT_LT(epe[epe.size() / 2], 0.5) << "median end-point error, frame " << i;
    for (const auto& f : dec.flow) {  // the navigator's LK vectors at its corners
      // the truth at the corner, bilinear between its four valid neighbours
      const int u = static_cast<int>(f.from.x), v = static_cast<int>(f.from.y);
      if (u < 0 || v < 0 || u + 1 >= truth.cols || v + 1 >= truth.rows) continue;
      const float a = f.from.x - u, b = f.from.y - v;
      bool ok = true;
      cv::Vec2f t(0, 0);
      for (int k = 0; k < 4; ++k) {
        const int du = k % 2, dv = k / 2;
        ok &= valid.at<uint8_t>(v + dv, u + du) != 0;
        t += truth.at<cv::Vec2f>(v + dv, u + du) * ((du ? a : 1 - a) * (dv ? b : 1 - b));
      }
      if (ok) lk_err.push_back(cv::norm(cv::Vec2f(f.to - f.from) - t));
    }
    prev = gray;
  }
  ASSERT_GT(lk_err.size(), 200u);
  std::nth_element(lk_err.begin(), lk_err.begin() + static_cast<long>(lk_err.size() / 2),
                   lk_err.end());
  EXPECT_LT(lk_err[lk_err.size() / 2], 0.5) << "median LK error against the truth, px";
}

TEST(RecordCli, DepthAndPosesReprojectWhereTheFlowSays) {
  const fs::path& d = sequence();
  cv::FileStorage fsr((d / "camera.yaml").string(), cv::FileStorage::READ);
  cv::Mat K;
  fsr["camera_matrix"] >> K;
  const double fx = K.at<double>(0, 0), fy = K.at<double>(1, 1), cx = K.at<double>(0, 2),
               cy = K.at<double>(1, 2);
  const std::vector<Pose> poses = read_poses(d / "poses.txt");
  std::vector<double> err;
  for (int i = 1; i < kFrames; ++i) {
    const cv::Mat depth =
        cv::imread((d / "depth" / name(i - 1, "png")).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat flow = cv::readOpticalFlow((d / "flow" / name(i, "flo")).string());
    const cv::Mat valid =
        cv::imread((d / "flow_valid" / name(i, "png")).string(), cv::IMREAD_UNCHANGED);
    const Eigen::Isometry3d X_21 = poses[i].X_WC.inverse() * poses[i - 1].X_WC;
    for (int v = 0; v < depth.rows; v += 4)
      for (int u = 0; u < depth.cols; u += 4) {
        const double z = depth.at<uint16_t>(v, u) * 1e-3;
        if (!valid.at<uint8_t>(v, u) || z <= 0) continue;
        const Eigen::Vector3d p = X_21 * Eigen::Vector3d((u - cx) / fx * z, (v - cy) / fy * z, z);
        const cv::Vec2f f = flow.at<cv::Vec2f>(v, u);
        err.push_back(
            std::hypot(fx * p.x() / p.z() + cx - (u + f[0]), fy * p.y() / p.z() + cy - (v + f[1])));
      }
  }
  ASSERT_GT(err.size(), 10000u);
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 0.02) << "median, px (depth is stored to the millimetre)";
  EXPECT_LT(err[err.size() * 99 / 100], 0.2) << "99th percentile, px";
}

TEST(RecordCli, VaryAndSeedsWriteOneSequencePerCombinationWithAnIndex) {
  const fs::path d = fs::path(testing::TempDir()) / "roverloop_record_vary";
  fs::remove_all(d);
  auto [st, out] = run("record " + kScenarios + "open_plain.yaml --frames 2 --no-video --out " +
                       d.string() + " --vary camera.sun_elevation_deg=15,45 --seeds 0..1");
  ASSERT_EQ(st, 0) << out;
  std::ifstream in(d / "index.json");
  const nlohmann::json index = nlohmann::json::parse(in);
  ASSERT_EQ(index.size(), 4u);
  EXPECT_TRUE(fs::exists(d / "seq_0003" / "frames" / name(1, "png")));
  EXPECT_TRUE(fs::exists(d / "index.csv"));
  // a bad --vary path is rejected before anything is written
  const fs::path bad = fs::path(testing::TempDir()) / "roverloop_record_bad";
  fs::remove_all(bad);
  std::tie(st, out) = run("record " + kScenarios + "open_plain.yaml --out " + bad.string() +
                          " --vary camera.sun_elevaton_deg=15,45");
  EXPECT_EQ(st, 2) << out;
  EXPECT_NE(out.find("sun_elevaton_deg"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(bad));
}

// The video is as deterministic as the frames. The H.264 encoder reads heap memory it has not
// written, so the two recordings run with different glibc fill bytes (MALLOC_PERTURB_): the
// stream may not depend on what the heap held before.
TEST(RecordCli, TwoIdenticalRecordingsWriteTheSameVideoBytes) {
  std::string video[2];
  const char* fill[2] = {"17", "85"};
  for (int i = 0; i < 2; ++i) {
    const fs::path d =
        fs::path(testing::TempDir()) / ("roverloop_record_same_" + std::to_string(i));
    fs::remove_all(d);
    setenv("MALLOC_PERTURB_", fill[i], 1);
    auto [st, out] = run("record " + kScenarios + "rock_ahead.yaml --frames 8 --out " + d.string());
    unsetenv("MALLOC_PERTURB_");
    ASSERT_EQ(st, 0) << out;
    video[i] = slurp(d / "video.mp4");
  }
  ASSERT_GT(video[0].size(), 1000u);
  EXPECT_TRUE(video[0] == video[1]) << "the video depends on the heap's earlier contents";
}

}  // namespace
