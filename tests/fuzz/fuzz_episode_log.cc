// The episodes.jsonl resume reader: the input is an episode log, read back and checked against
// a fixed sweep of two configurations and three seeds, then summarised as `sweep` does.
#include "tests/fuzz/fuzz_common.h"
#include "tools/input_error.h"
#include "tools/sweep_records.h"

namespace {

roverloop::SweepSpec fixed_spec() {
  roverloop::SweepSpec s;
  s.file = "fuzz.yaml";
  s.axes = {"nav.avoid.ttc_threshold_s"};
  s.configs = {{0, "a.yaml", {{"nav.avoid.ttc_threshold_s", "2"}}, "0123456789abcdef"},
               {1, "a.yaml", {{"nav.avoid.ttc_threshold_s", "3"}}, "fedcba9876543210"}};
  s.seeds = {0, 1, 2};
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const roverloop::SweepSpec spec = fixed_spec();
  try {
    const roverloop::EpisodeLog log =
        roverloop::parse_episode_log(roverloop::fuzz::as_text(data, size), "episodes.jsonl");
    roverloop::check_episode_log(spec, log, "episodes.jsonl");
    (void)roverloop::summary_csv(spec, log.records);
    (void)roverloop::summary_table(spec, log.records);
  } catch (const roverloop::InputError&) {
  }
  return 0;
}
