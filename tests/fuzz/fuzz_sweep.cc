// The sweep-file loader: the input is a sweep file in a folder beside links to the shipped
// scenarios (so the seed corpus's relative paths resolve), and its plan is listed.
#include "tests/fuzz/fuzz_common.h"
#include "tools/input_error.h"
#include "tools/sweep.h"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const fs::path& d = roverloop::fuzz::scratch();
  fs::create_directories(d / "sweeps");
  for (const auto& e : fs::directory_iterator(ROVERLOOP_SOURCE_DIR "/scenarios"))
    if (e.path().extension() == ".yaml" && !fs::exists(d / e.path().filename()))
      fs::create_symlink(e.path(), d / e.path().filename());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = roverloop::fuzz;
  const fs::path file = fz::scratch() / "sweeps" / "fuzz.yaml";
  fz::write(file, fz::as_text(data, size));
  try {
    const roverloop::SweepSpec spec = roverloop::load_sweep(file.string());
    (void)spec.episodes();
  } catch (const roverloop::InputError&) {
  }
  return 0;
}
