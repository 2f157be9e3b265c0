// Output files: whole or not at all, every failure an InputError naming the file.
#include "tools/output_file.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>

#include "tools/input_error.h"

namespace roverloop {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("roverloop_output_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

size_t entries(const fs::path& d) {
  return static_cast<size_t>(std::distance(fs::directory_iterator(d), fs::directory_iterator()));
}

TEST(OutputFile, AppearsOnlyWhenCommittedAndLeavesNoTemporaryFile) {
  const fs::path d = fresh_dir("commit");
  {
    OutputFile f((d / "a.txt").string());
    f << "line " << 1 << "\n";
    EXPECT_FALSE(fs::exists(d / "a.txt"));  // only the hidden temporary so far
    f.commit();
  }
  EXPECT_EQ(slurp(d / "a.txt"), "line 1\n");
  EXPECT_EQ(entries(d), 1u);
  {  // dropped without commit: the old file stays, the temporary goes
    OutputFile f((d / "a.txt").string());
    f << "half";
  }
  EXPECT_EQ(slurp(d / "a.txt"), "line 1\n");
  EXPECT_EQ(entries(d), 1u);
}

TEST(OutputFile, WritesThroughASymbolicLinkToItsTarget) {
  const fs::path d = fresh_dir("link");
  fs::create_directories(d / "real");
  fs::create_symlink(d / "real" / "x.json", d / "x.json");
  write_file((d / "x.json").string(), "{}\n");
  EXPECT_TRUE(fs::is_symlink(d / "x.json"));
  EXPECT_EQ(slurp(d / "real" / "x.json"), "{}\n");
}

TEST(OutputFile, AFullDeviceIsAnErrorNamingTheFile) {
  const fs::path d = fresh_dir("full");
  fs::create_symlink("/dev/full", d / "summary.json");
  try {
    write_file((d / "summary.json").string(), "{}\n");
    FAIL() << "a write to /dev/full succeeded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left"), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_file("/dev/full", std::string(3 << 20, 'x')), InputError);  // > the buffer
  EXPECT_NO_THROW(write_file("/dev/null", "x"));  // a device that takes data is fine
}

TEST(OutputFile, AFailedWriteKeepsTheOldFileWhole) {
  const fs::path d = fresh_dir("efbig");
  write_file((d / "trajectory.csv").string(), "old\n");
  // a file size limit makes the kernel refuse the write part-way (EFBIG instead of SIGXFSZ)
  struct sigaction ignore = {}, old_action = {};
  ignore.sa_handler = SIG_IGN;
  sigaction(SIGXFSZ, &ignore, &old_action);
  struct rlimit old_limit = {};
  getrlimit(RLIMIT_FSIZE, &old_limit);
  const struct rlimit small = {4096, old_limit.rlim_max};
  setrlimit(RLIMIT_FSIZE, &small);
  bool threw = false;
  try {
    write_file((d / "trajectory.csv").string(), std::string(10000, 'n'));
  } catch (const InputError& e) {
    threw = true;
    EXPECT_NE(std::string(e.what()).find("trajectory.csv"), std::string::npos) << e.what();
  }
  setrlimit(RLIMIT_FSIZE, &old_limit);
  sigaction(SIGXFSZ, &old_action, nullptr);
  EXPECT_TRUE(threw);
  EXPECT_EQ(slurp(d / "trajectory.csv"), "old\n");
  EXPECT_EQ(entries(d), 1u);
}

TEST(OutputFile, AFolderOrAMissingFolderIsAnError) {
  const fs::path d = fresh_dir("folder");
  EXPECT_THROW(write_file(d.string(), "x"), InputError);
  EXPECT_THROW(write_file((d / "no" / "such" / "x.json").string(), "x"), InputError);
}

TEST(WriteImage, AnExtensionNoEncoderKnowsIsAnInputError) {
  const fs::path d = fresh_dir("image");
  const cv::Mat m(4, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  try {
    write_image((d / "map.xyz").string(), m);
    FAIL() << "no error for .xyz";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("map.xyz"), std::string::npos) << e.what();
  }
  EXPECT_THROW(write_image((d / "map").string(), m), InputError);
  write_image((d / "map.png").string(), m);
  EXPECT_GT(fs::file_size(d / "map.png"), 0u);
  EXPECT_EQ(entries(d), 1u);
}

bool mapped(const std::string& library) {
  return slurp("/proc/self/maps").find(library) != std::string::npos;
}

// In a process of its own (the death test runs the test binary again): whether other tests
// loaded the media module before does not matter.
void pngs_need_no_opencv_codecs(const fs::path& d) {
  const cv::Mat m(8, 8, CV_16UC1, cv::Scalar(1234));
  write_image((d / "depth.png").string(), m, 3);
  if (mapped("libopencv_imgcodecs") || mapped("libroverloop_media")) std::exit(1);
  write_image((d / "depth.tif").string(), m);  // not a PNG: the module's encoders
  if (!mapped("libroverloop_media") || !mapped("libopencv_imgcodecs")) std::exit(2);
  std::exit(fs::file_size(d / "depth.tif") > 0 ? 0 : 3);
}

TEST(WriteImage, APngIsWrittenWithoutLoadingOpenCVsCodecsAndOtherFormatsLoadThem) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const fs::path d = fresh_dir("lazy");
  EXPECT_EXIT(pngs_need_no_opencv_codecs(d), testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace roverloop
