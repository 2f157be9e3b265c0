// Navigator benchmark at 352x280, 150 corners, 8 clusters, one thread: each stage and the
// whole frame on a looming textured scene. `bench_nav --memory` instead replays 1000 frames and
// prints peak RSS and private memory (RSS minus shared-library pages).
#include <benchmark/benchmark.h>

#include <cstring>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

#include "nav/navigator.h"
#include "tools/synthetic.h"

using namespace roverloop;

namespace {

// 60 frames driving at 0.05 m/frame towards a textured slope 4 m away, and back (ping-pong),
// so that any number of frames is one continuous motion.
const std::vector<cv::Mat>& frames() {
  static const std::vector<cv::Mat> f = [] {
    synth::Scene s;
    s.velocity_m_per_frame = {0.0, 0.0, 0.03};
    s.planes.push_back({4.0, {}, 120.0, 4});
    synth::SceneRenderer r(s);
    std::vector<cv::Mat> v;
    for (int i = 0; i < 60; ++i) v.push_back(r.render(i));
    for (int i = 58; i > 0; --i) v.push_back(v[i]);
    return v;
  }();
  return f;
}

void BM_Corners(benchmark::State& st) {
  nav::CornerDetector det(nav::CornerParams{});
  nav::CornerResult r;
  size_t i = 0;
  for (auto _ : st) {
    det.detect(frames()[i++ % frames().size()], r);
    benchmark::DoNotOptimize(r.corners.data());
  }
}
BENCHMARK(BM_Corners);

void BM_Kmeans(benchmark::State& st) {
  nav::CornerDetector det(nav::CornerParams{});
  nav::CornerResult r;
  det.detect(frames()[0], r);
  nav::Clusterer k(nav::ClusterParams{});
  nav::ClusterResult out;
  std::mt19937_64 rng(1);
  for (auto _ : st) {
    k.cluster(r.corners, rng, out);
    benchmark::DoNotOptimize(out.labels.data());
  }
}
BENCHMARK(BM_Kmeans);

void BM_Pyramid(benchmark::State& st) {
  nav::Pyramid p;
  size_t i = 0;
  for (auto _ : st) p.build(frames()[i++ % frames().size()], nav::LkParams{}.max_level);
}
BENCHMARK(BM_Pyramid);

void BM_LucasKanade(benchmark::State& st) {
  const nav::LkParams lp;
  nav::CornerDetector det(nav::CornerParams{});
  nav::CornerResult r;
  det.detect(frames()[10], r);
  nav::Pyramid a, b;
  a.build(frames()[10], lp.max_level);
  b.build(frames()[11], lp.max_level);
  nav::PyramidLk lk(lp);
  std::vector<cv::Point2f> to;
  std::vector<nav::TrackStatus> s;
  std::vector<float> e;
  for (auto _ : st) {
    lk.track(a, b, r.corners, to, s, e);
    benchmark::DoNotOptimize(to.data());
  }
  st.counters["features"] = static_cast<double>(r.corners.size());
}
BENCHMARK(BM_LucasKanade);

void BM_Foe(benchmark::State& st) {
  nav::Navigator n(nav::NavParams{});
  n.step({frames()[10], 0.0, std::nullopt, std::nullopt, std::nullopt});
  const std::vector<nav::FlowVector> flow =
      n.step({frames()[11], 1 / 7.0, std::nullopt, std::nullopt, std::nullopt}).flow;
  nav::FoeEstimator f(nav::FoeParams{});
  nav::FoeResult r;
  for (auto _ : st) {
    f.estimate(flow, r);
    benchmark::DoNotOptimize(r.foe);
  }
  st.counters["vectors"] = static_cast<double>(flow.size());
}
BENCHMARK(BM_Foe);

// the whole navigator step: track, FOE, TTC, k-means, behaviours, top-up detection; argument 0
// the paper preset, 1 the robust one (with a gyro, a heading and odometry on every frame)
void BM_Frame(benchmark::State& st) {
  nav::NavParams p;
  const bool robust = st.range(0) == 1;
  if (robust) nav::nav_preset("robust", p);
  st.SetLabel(p.preset);
  nav::Navigator n(p);
  size_t i = 0;
  double detect_frames = 0;
  for (auto _ : st) {
    nav::Frame f{frames()[i % frames().size()], i / 7.0, std::nullopt, std::nullopt, std::nullopt};
    if (robust) {
      f.gyro_radps = cv::Vec3d(0, 0, 0);
      f.heading_rad = 0.0;
      f.speed_mps = 0.03 * 7.0;
    }
    const nav::Decision& d = n.step(f);
    detect_frames += d.new_corners > 0;
    ++i;
  }
  st.counters["redetect_share"] = detect_frames / static_cast<double>(i);
}
BENCHMARK(BM_Frame)->Arg(0)->Arg(1)->ComputeStatistics("median", [](const std::vector<double>& v) {
  std::vector<double> c = v;
  std::nth_element(c.begin(), c.begin() + c.size() / 2, c.end());
  return c[c.size() / 2];
});

long status_kb(const char* file, const char* key) {
  std::ifstream in(file);
  long total = 0;
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key, 0) == 0) total += std::stol(line.substr(std::strlen(key)));
  return total;
}

// frames are rendered one at a time (not held), so the figures are the navigator's and the
// process's own, as in a replay that reads frames from disk
int memory_report() {
  synth::Scene s;
  s.velocity_m_per_frame = {0.0, 0.0, 0.03};
  s.planes.push_back({4.0, {}, 120.0, 4});
  const synth::SceneRenderer r(s);
  nav::Navigator n(nav::NavParams{});
  for (int i = 0; i < 1000; ++i) {
    const int k = i % 118, f = k < 60 ? k : 118 - k;  // ping-pong over 60 frames of motion
    n.step({r.render(f), i / 7.0, std::nullopt, std::nullopt, std::nullopt});
  }
  const long hwm = status_kb("/proc/self/status", "VmHWM:");
  const long rss = status_kb("/proc/self/status", "VmRSS:");
  const long priv = status_kb("/proc/self/smaps_rollup", "Private_Clean:") +
                    status_kb("/proc/self/smaps_rollup", "Private_Dirty:");
  std::printf("| navigator on 1000 frames rendered one at a time (352x280) | value |\n");
  std::printf("|---|---|\n| peak RSS | %.1f MB |\n| RSS at the end | %.1f MB |\n", hwm / 1024.0,
              rss / 1024.0);
  std::printf("| private (RSS minus shared pages) | %.1f MB |\n", priv / 1024.0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--memory") == 0) return memory_report();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
