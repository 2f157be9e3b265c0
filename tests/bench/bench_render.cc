// One camera frame of the default world at 352x280 (draw + readback + sky + sensor noise), with
// and without terrain level of detail and the baked shadow map. Run with LP_NUM_THREADS=1 or 2
// (llvmpipe's rasteriser threads). Counters: triangles drawn per frame, and the median split of a
// frame into its stages (ms; the GL waited for after each pass).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "sim/ground_truth.h"
#include "sim/renderer.h"
#include "sim/scenario.h"
#include "sim/scenario_file.h"
#include "sim/world.h"

using namespace roverloop;

static sim::Scenario default_world() {
  const std::string path = std::string(ROVERLOOP_SOURCE_DIR) + "/scenarios/default.yaml";
  return sim::read_scenario<sim::Scenario>(sim::load_layered(path, {}), path);
}

// args: lod_error_px x 10 (0 = full detail everywhere, 30 = the default), shadows off/on, ground
// truth (depth and ids) off/on
static void BM_RenderFrame(benchmark::State& st) {
  sim::Scenario s = default_world();
  s.camera.lod_error_px = 0.1 * static_cast<double>(st.range(0));
  if (!st.range(1)) s.camera.shadow_map_px = 0;
  sim::World w(s);
  sim::Renderer r(s.camera, w, 1);
  const sim::Renderer::View v{w.rover().X_WB * sim::camera_in_body(s.camera), w.rover().X_WB};
  const auto outputs =
      st.range(2) ? sim::Renderer::Outputs::kGroundTruth : sim::Renderer::Outputs::kColour;
  sim::CameraImage img;
  for (auto _ : st) {
    r.render(v, v, img, outputs);
    benchmark::DoNotOptimize(img.gray.data);
  }
  // the split of a frame (glFinish after each GL pass), as the median of a few timed frames
  r.set_timed(true);
  std::vector<sim::Renderer::StageTimes> t(15);
  for (auto& f : t) r.render(v, v, img, outputs), f = r.last_times();
  auto median_ms = [&t](double sim::Renderer::StageTimes::*stage) {
    std::vector<double> x;
    for (const auto& f : t) x.push_back(f.*stage / 1000);
    std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
    return x[x.size() / 2];
  };
  st.counters["geometry_ms"] = median_ms(&sim::Renderer::StageTimes::geometry_us);
  st.counters["shade_ms"] = median_ms(&sim::Renderer::StageTimes::shade_us);
  st.counters["readback_ms"] = median_ms(&sim::Renderer::StageTimes::readback_us);
  st.counters["lens_ms"] = median_ms(&sim::Renderer::StageTimes::lens_us);
  st.counters["sensor_ms"] = median_ms(&sim::Renderer::StageTimes::sensor_us);
  st.counters["terrain_tri"] = static_cast<double>(r.last_triangles().terrain);
  st.counters["rock_tri"] = static_cast<double>(r.last_triangles().rocks);
  st.counters["rover_tri"] = static_cast<double>(r.last_triangles().rover);
}
BENCHMARK(BM_RenderFrame)
    ->ArgNames({"lod", "shadows", "gt"})
    ->Args({0, 1, 0})
    ->Args({10, 1, 0})
    ->Args({20, 1, 0})
    ->Args({30, 0, 0})
    ->Args({30, 1, 0})
    ->Args({30, 1, 1})
    ->Args({40, 1, 0})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

// ground truth of one frame pair: flow with occlusion test, FOE, per-pixel TTC
static void BM_GroundTruth(benchmark::State& st) {
  const sim::Scenario s = default_world();
  sim::World w(s);
  sim::Renderer r(s.camera, w, 1);
  const Eigen::Isometry3d X1 = w.rover().X_WB * sim::camera_in_body(s.camera);
  const Eigen::Isometry3d X2 = X1 * Eigen::Translation3d(0, 0, 0.03);
  sim::CameraImage a, b;
  r.render(X1, w.rover().X_WB, a);
  r.render(X2, w.rover().X_WB, b);
  const cv::Mat rays = r.intrinsics().rays();
  for (auto _ : st) {
    const sim::FlowTruth f = sim::flow_truth(r.intrinsics(), rays, a, X1, b, X2);
    const auto foe = sim::foe_truth(r.intrinsics(), X1, X2);
    const cv::Mat ttc = sim::ttc_truth(rays, b, X1, X2, 1 / 7.0);
    benchmark::DoNotOptimize(f.flow.data);
    benchmark::DoNotOptimize(ttc.data);
    benchmark::DoNotOptimize(foe);
  }
}
BENCHMARK(BM_GroundTruth)->Unit(benchmark::kMillisecond)->MinTime(1.0);

BENCHMARK_MAIN();
