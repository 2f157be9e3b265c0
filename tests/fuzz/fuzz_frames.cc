// The frame readers of `replay` and the navigator behind them: the input is an image file
// (any format OpenCV decodes), read as a two-frame sequence of itself and tracked. Decoders'
// refusals must be InputErrors; any image that decodes must go through the navigator.
#include <cstdlib>

#include "nav/navigator.h"
#include "tests/fuzz/fuzz_common.h"
#include "tools/frame_source.h"
#include "tools/input_error.h"

namespace fs = std::filesystem;

namespace {
// OpenCV's cap on decoded pixels: 4 MP keeps an input's memory within libFuzzer's limit
constexpr const char* kMaxPixels = "4194304";
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setenv("OPENCV_IO_MAX_IMAGE_PIXELS", kMaxPixels, 1);
  setenv("OPENCV_LOG_LEVEL", "SILENT", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = roverloop::fuzz;
  const fs::path a = fz::scratch() / "frame_0.png", b = fz::scratch() / "frame_1.png";
  fz::write(a, fz::as_text(data, size));
  fs::copy_file(a, b, fs::copy_options::overwrite_existing);
  try {
    auto src = roverloop::open_source({a.string(), b.string()}, 7.0);
    roverloop::nav::Navigator navigator(roverloop::nav::NavParams{});
    roverloop::SourceFrame f;
    while (src->next(f)) navigator.step({f.gray, f.t_s, std::nullopt, std::nullopt, std::nullopt});
  } catch (const roverloop::InputError&) {
  }
  return 0;
}
