// The scenario loader with --set overrides: the input is a scenario file, optionally followed by
// a NUL byte and --set overrides one per line. Anything but an InputError escaping is a finding.
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_common.h"
#include "tools/input_error.h"
#include "tools/scenario_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = roverloop::fuzz;
  const std::string_view in = fz::as_text(data, size);
  const size_t nul = in.find('\0');
  const std::filesystem::path file = fz::scratch() / "scenario.yaml";
  fz::write(file, in.substr(0, nul));
  std::vector<std::string> set;
  if (nul != std::string_view::npos) {
    std::string_view rest = in.substr(nul + 1);
    for (size_t a = 0; a <= rest.size();) {
      const size_t b = std::min(rest.find('\n', a), rest.size());
      set.emplace_back(rest.substr(a, b - a));
      a = b + 1;
    }
  }
  for (const bool episode : {false, true}) {
    try {
      roverloop::load_scenario(file.string(), set, episode);
    } catch (const roverloop::InputError&) {
    }
  }
  return 0;
}
