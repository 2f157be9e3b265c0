// One camera frame of the default world at 352x280 (draw + readback + sky + sensor noise), with
// and without terrain level of detail and the baked shadow map. Run with LP_NUM_THREADS=1 or 2
// (llvmpipe's rasteriser threads). Counters: triangles drawn per frame.
#include <benchmark/benchmark.h>

#include "sim/renderer.h"
#include "sim/scenario_file.h"
#include "sim/world.h"

using namespace roverloop;

static sim::WorldScenario default_world() {
  const std::string path = std::string(ROVERLOOP_SOURCE_DIR) + "/scenarios/default.yaml";
  return sim::read_scenario<sim::WorldScenario>(sim::load_layered(path, {}), path);
}

// args: level of detail on/off, shadows on/off
static void BM_RenderFrame(benchmark::State& st) {
  sim::WorldScenario s = default_world();
  if (st.range(0) >= 0) s.camera.lod_cell_px = static_cast<double>(st.range(0));
  if (!st.range(1)) s.camera.shadow_map_px = 0;
  sim::World w(s);
  sim::Renderer r(s.camera, w, 1);
  const Eigen::Isometry3d X_BC = sim::camera_in_body(s.camera);
  sim::CameraImage img;
  for (auto _ : st) {
    r.render(w.rover().X_WB * X_BC, w.rover().X_WB, img);
    benchmark::DoNotOptimize(img.gray.data);
  }
  st.counters["terrain_tri"] = static_cast<double>(r.last_triangles().terrain);
  st.counters["rock_tri"] = static_cast<double>(r.last_triangles().rocks);
}
BENCHMARK(BM_RenderFrame)
    ->ArgNames({"lod", "shadows"})
    ->Args({0, 0})
    ->Args({4, 0})
    ->Args({8, 0})
    ->Args({16, 0})
    ->Args({8, 1})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

BENCHMARK_MAIN();
