// The sequence writer writes on a thread of its own: every frame arrives, in order, and a file
// that cannot be written stops the sequence with an error instead of leaving a gap.
#include "tools/sequence_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "tools/input_error.h"

namespace roverloop {
namespace {

namespace fs = std::filesystem;

sim::CameraImage frame(int i) {
  sim::CameraImage img;
  img.rgb = cv::Mat(48, 64, CV_8UC3, cv::Scalar(i, 2 * i, 3 * i));
  img.gray = cv::Mat(48, 64, CV_8UC1, cv::Scalar(i));
  img.depth_m = cv::Mat(48, 64, CV_32F, cv::Scalar(2.0f + 0.01f * static_cast<float>(i)));
  img.instances = cv::Mat(48, 64, CV_16U, cv::Scalar(0));
  return img;
}

sim::Intrinsics intrinsics() {
  sim::CameraParams p;
  p.width_px = 64;
  p.height_px = 48;
  return sim::Intrinsics::from(p);
}

Eigen::Isometry3d pose(int i) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0, 0, 0.05 * i);  // forward along the optical axis
  return X;
}

fs::path scratch(const char* name) {
  const fs::path d = fs::temp_directory_path() / ("roverloop_sequence_writer_" + std::string(name));
  fs::remove_all(d);
  return d;
}

TEST(SequenceWriter, EveryFrameArrivesInOrderThroughASmallQueue) {
  const fs::path dir = scratch("order");
  SequenceOptions o;
  o.queue_frames = 2;  // the renderer outruns the writer: add() waits
  constexpr int kFrames = 12;
  {
    SequenceWriter w(dir.string(), intrinsics(), o);
    for (int i = 0; i < kFrames; ++i) w.add(0.1 * i, frame(i), pose(i));
    EXPECT_EQ(w.finish(), kFrames);
  }
  for (int i = 0; i < kFrames; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", i);
    const cv::Mat bgr = cv::imread((dir / "rgb" / name).string());
    ASSERT_FALSE(bgr.empty()) << name;
    EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(3 * i, 2 * i, i)) << name;  // this frame's
    if (i > 0) {
      EXPECT_TRUE(fs::exists(dir / "flow" / (std::string(name, 6) + ".flo")));
    }
  }
  std::ifstream poses(dir / "poses.txt");
  int lines = 0;
  for (std::string l; std::getline(poses, l);) lines += l[0] != '#';
  EXPECT_EQ(lines, kFrames);
  fs::remove_all(dir);
}

TEST(SequenceWriter, AFileThatCannotBeWrittenIsAnErrorNotAGap) {
  const fs::path dir = scratch("error");
  SequenceWriter w(dir.string(), intrinsics(), SequenceOptions{});
  fs::remove_all(dir / "depth");
  std::ofstream(dir / "depth") << "a file where the depth folder was";
  bool thrown = false;
  try {
    for (int i = 0; i < 20; ++i) w.add(0.1 * i, frame(i), pose(i));
    w.finish();
  } catch (const InputError& e) {
    thrown = true;
    EXPECT_NE(std::string(e.what()).find("depth"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(thrown);
  EXPECT_FALSE(fs::exists(dir / "rgb" / "000001.png"));  // nothing after the failed frame
  fs::remove_all(dir);
}

TEST(SequenceWriter, DestroyedWithoutFinishStopsItsThread) {
  const fs::path dir = scratch("abandon");
  {
    SequenceWriter w(dir.string(), intrinsics(), SequenceOptions{});
    for (int i = 0; i < 6; ++i) w.add(0.1 * i, frame(i), pose(i));
  }  // returns: the thread stopped
  EXPECT_FALSE(fs::exists(dir / "camera.yaml"));  // never finished, never claimed whole
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roverloop
