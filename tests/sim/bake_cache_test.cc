// The bake cache: a renderer that loads a world's baked light draws what one that bakes it draws,
// bit for bit; an entry that is not whole is a miss; the folder keeps only the newest entries.
#include "sim/render/bake_cache.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "sim/renderer.h"
#include "test_scenarios.h"

namespace roverloop::sim {
namespace {
namespace fs = std::filesystem;

// Relief, a rock in the sun and one in its shadow (the sun is behind, on the left): the terrain's
// light map and the rocks' shadow factors both matter.
WorldScenario lit_world() {
  WorldScenario s = testing_scenarios::flat();
  s.world.terrain.rms_slope_deg = 3.0;
  s.world.rocks.explicit_rocks = {{-2.5, 0.5, 0.6, 0.5, false}, {-2.1, 0.1, 0.25, 0.15, true}};
  s.camera.read_noise_grey = 0;
  s.camera.electrons_per_grey = 0;
  return s;
}

// A fresh folder under the system's temporary one, removed with the object; the process's bake
// cache points at it while it lives.
struct CacheFolder {
  fs::path dir =
      fs::temp_directory_path() / ("roverloop_bake_cache_test_" + std::to_string(::getpid()));
  CacheFolder() {
    fs::remove_all(dir);
    Renderer::use_bake_cache(dir);
  }
  ~CacheFolder() {
    Renderer::use_bake_cache({});
    fs::remove_all(dir);
  }
  std::vector<fs::path> entries() const {
    std::vector<fs::path> v;
    if (fs::exists(dir))
      for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path());
    return v;
  }
};

cv::Mat frame(const WorldScenario& s, const World& w, bool* cached = nullptr) {
  Renderer r(s.camera, w, 1);
  if (cached) *cached = r.light_cached();
  CameraImage img;
  r.render(w.rover().X_WB * camera_in_body(s.camera), w.rover().X_WB, img);
  return img.rgb;
}

TEST(BakeCache, ALoadedLightDrawsTheFrameTheBakedLightDraws) {
  const WorldScenario s = lit_world();
  const World w(s);
  const cv::Mat baked = frame(s, w);  // no cache
  CacheFolder cache;
  bool cached = true;
  const cv::Mat first = frame(s, w, &cached);
  EXPECT_FALSE(cached);
  ASSERT_EQ(cache.entries().size(), 1u);
  const cv::Mat second = frame(s, w, &cached);
  EXPECT_TRUE(cached);
  EXPECT_EQ(cv::norm(baked, first, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(baked, second, cv::NORM_INF), 0.0);

  // another sun is another entry, and another light
  WorldScenario evening = s;
  evening.camera.sun_elevation_deg = 15;
  const cv::Mat low_sun = frame(evening, w, &cached);
  EXPECT_FALSE(cached);
  EXPECT_EQ(cache.entries().size(), 2u);
  EXPECT_GT(cv::norm(baked, low_sun, cv::NORM_INF), 0.0);
}

TEST(BakeCache, ATruncatedEntryIsAMissAndIsBakedAgain) {
  const WorldScenario s = lit_world();
  const World w(s);
  CacheFolder cache;
  const cv::Mat baked = frame(s, w);
  ASSERT_EQ(cache.entries().size(), 1u);
  const fs::path entry = cache.entries().front();
  const auto whole = fs::file_size(entry);
  fs::resize_file(entry, whole / 2);
  bool cached = true;
  EXPECT_EQ(cv::norm(baked, frame(s, w, &cached), cv::NORM_INF), 0.0);
  EXPECT_FALSE(cached);
  EXPECT_EQ(fs::file_size(entry), whole);  // written again, whole
  frame(s, w, &cached);
  EXPECT_TRUE(cached);
}

TEST(BakeCache, AnEntryForAnotherKeyOrSizeIsAMiss) {
  CacheFolder cache;
  render::BakedLight b;
  b.levels.push_back({2, 2, {1, 2, 3, 4}});
  b.levels.push_back({1, 1, {5}});
  b.xy = Eigen::Vector4f(0.1f, 0.2f, 0.5f, 0.5f);
  b.rock_shadow = {0.25f, 1.f};
  render::save_baked_light(cache.dir, 42, b, 16);
  const std::optional<render::BakedLight> back = render::load_baked_light(cache.dir, 42);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->levels.size(), 2u);
  EXPECT_EQ(back->levels[0].texels, b.levels[0].texels);
  EXPECT_EQ(back->levels[1].texels, b.levels[1].texels);
  EXPECT_EQ(back->xy, b.xy);
  EXPECT_EQ(back->rock_shadow, b.rock_shadow);
  EXPECT_FALSE(render::load_baked_light(cache.dir, 43));
  // an entry renamed to another key's name is not that key's
  fs::rename(cache.entries().front(), cache.dir / "000000000000002b.light");
  EXPECT_FALSE(render::load_baked_light(cache.dir, 43));
}

TEST(BakeCache, TheFolderKeepsTheNewestEntries) {
  CacheFolder cache;
  render::BakedLight b;
  b.levels.push_back({1, 1, {7}});
  for (uint64_t key = 1; key <= 5; ++key) {
    render::save_baked_light(cache.dir, key, b, 3);
    // distinct modification times in the order of writing, whatever the file system's
    // resolution, all before the next write's
    fs::last_write_time(cache.dir / ("000000000000000" + std::to_string(key) + ".light"),
                        fs::file_time_type::clock::now() - std::chrono::seconds(100 - key));
  }
  EXPECT_EQ(cache.entries().size(), 3u);
  EXPECT_FALSE(render::load_baked_light(cache.dir, 1));
  EXPECT_FALSE(render::load_baked_light(cache.dir, 2));
  EXPECT_TRUE(render::load_baked_light(cache.dir, 5));
}

int thread_count() {
  int n = 0;
  for ([[maybe_unused]] const auto& t : fs::directory_iterator("/proc/self/task")) ++n;
  return n;
}

// A batch prepares a context before it forks its episodes; a renderer that takes it draws what a
// renderer with a context of its own draws, and the process keeps one thread (or it could not
// fork episodes without exec). A renderer that ends leaves its context to the next.
TEST(PreparedContext, DrawsWhatAFreshContextDrawsAndStartsNoThread) {
  if (thread_count() > 1) GTEST_SKIP() << "needs a process of its own (CTest runs it so)";
  setenv("LP_NUM_THREADS", "0", 1);
  const WorldScenario s = lit_world();
  ASSERT_TRUE(Renderer::prepare(s.camera));
  EXPECT_TRUE(Renderer::prepared());
  EXPECT_EQ(thread_count(), 1);
  const World w(s);
  const Eigen::Isometry3d X_WC = w.rover().X_WB * camera_in_body(s.camera);
  CameraImage prepared, fresh;
  {
    Renderer a(s.camera, w, 1);
    EXPECT_FALSE(Renderer::prepared());  // taken
    Renderer b(s.camera, w, 1);          // a context of its own
    a.render(X_WC, w.rover().X_WB, prepared);
    b.render(X_WC, w.rover().X_WB, fresh);
  }
  EXPECT_EQ(cv::norm(prepared.rgb, fresh.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(prepared.depth_m, fresh.depth_m, cv::NORM_INF), 0.0);
  EXPECT_TRUE(Renderer::prepared());  // left by the first renderer that ended
  // and a renderer on a context left by another draws the same again
  CameraImage again;
  Renderer(s.camera, w, 1).render(X_WC, w.rover().X_WB, again);
  EXPECT_EQ(cv::norm(prepared.rgb, again.rgb, cv::NORM_INF), 0.0);
  // the fresh context started Mesa's shader-cache thread: prepare refuses from now on
  EXPECT_GT(thread_count(), 1);
  EXPECT_FALSE(Renderer::prepare(s.camera));
}

}  // namespace
}  // namespace roverloop::sim
