// Physics step of the default world (terrain + k = 0.05 rock field on 30 m x 30 m + the rover on
// its 10 ray contacts) at 240 Hz, one thread: time per step and simulated seconds per second.
#include <benchmark/benchmark.h>

#include "sim/scenario.h"
#include "sim/scenario_file.h"
#include "sim/world.h"

using namespace roverloop;

static sim::Scenario default_world() {
  const std::string path = std::string(ROVERLOOP_SOURCE_DIR) + "/scenarios/default.yaml";
  sim::Scenario s = sim::read_scenario<sim::Scenario>(sim::load_layered(path, {}), path);
  return s;
}

static void BM_PhysicsStep(benchmark::State& st) {
  sim::World w(default_world());
  int64_t i = 0;
  for (auto _ : st) {
    const double t = static_cast<double>(i++) / 240.0;
    w.set_tracks(0.2, 0.2 * std::cos(0.1 * t));  // wander through the field
    w.step();
  }
  st.counters["realtime_x"] =
      benchmark::Counter(static_cast<double>(st.iterations()) / 240.0, benchmark::Counter::kIsRate);
  st.counters["rocks"] = static_cast<double>(w.rocks().size());
}
BENCHMARK(BM_PhysicsStep)->MinTime(2.0);

// 60 simulated seconds from a fresh world, as one episode's physics would cost
static void BM_Physics60s(benchmark::State& st) {
  const sim::Scenario s = default_world();
  for (auto _ : st) {
    st.PauseTiming();
    sim::World w(s);
    st.ResumeTiming();
    for (int i = 0; i < 240 * 60; ++i) {
      w.set_tracks(0.2, 0.18);
      w.step();
    }
  }
}
BENCHMARK(BM_Physics60s)->Unit(benchmark::kMillisecond)->Iterations(3);

BENCHMARK_MAIN();
