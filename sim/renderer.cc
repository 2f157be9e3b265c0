#include "sim/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "sim/process.h"
#include "sim/render/context.h"
#include "sim/render/geometry.h"
#include "sim/render/passes.h"
#include "sim/render/rock_draw.h"
#include "sim/render/sun_bake.h"
#include "sim/render/terrain_lod.h"

namespace roverloop::sim {

namespace {
std::filesystem::path& bake_cache_dir() {  // Renderer::use_bake_cache's folder
  static std::filesystem::path dir;
  return dir;
}
}  // namespace

void Renderer::use_bake_cache(std::filesystem::path dir) { bake_cache_dir() = std::move(dir); }

struct Renderer::Gl {
  render::Context context;  // first: the other members' GL objects live in it
  render::Passes passes;
  render::BakePrograms bake_programs;
  render::SceneGeometry scene;
  render::LightMap light;
  cv::Mat rgba;     // CV_8UC4, top row first (the view is drawn upside down)
  cv::Mat surface;  // CV_32FC2 pass 1's surface (ground truth), top row first
  cv::Mat accum;    // CV_32FC4 sub-frame colour sum (motion blur)
  Gl(int w, int h) : context(w, h), passes(w, h), width(w), height(h) {}
  int width, height;
};

namespace {

// A small scene that draws with every program and state a renderer uses: relief, a rock in the
// sun with one in its shadow, the rover; light and shadow maps of 64 texels (the programs'
// variants do not depend on a texture's size).
WorldScenario warm_up_scene(const CameraParams& p) {
  WorldScenario s;
  s.world.rocks.random = false;
  s.world.terrain.size_m = 4.0;
  s.world.terrain.rms_slope_deg = 2.0;
  s.world.rocks.explicit_rocks = {{1.0, 0.2, 0.4, 0.3, false}, {1.3, -0.1, 0.2, 0.1, true}};
  s.rover.start.x_m = 0.0;
  s.camera = p;
  s.camera.light_map_px = 64;
  if (s.camera.shadow_map_px > 0) s.camera.shadow_map_px = 64;
  return s;
}

}  // namespace

std::unique_ptr<Renderer::Gl>& Renderer::prepared_gl() {
  // never destroyed: a context kept to the end goes with the process (destroying it at exit
  // would only cost time, and would run after Mesa's own exit handlers)
  static auto* gl = new std::unique_ptr<Gl>();
  return *gl;
}

bool Renderer::prepare(const CameraParams& p) {
  const char* threads = std::getenv("LP_NUM_THREADS");
  if (!threads || std::string(threads) != "0" || !single_threaded_process()) return false;
  // Mesa's shader cache runs a thread of its own: off while this context is made (the programs
  // compiled here are kept in it, so there is nothing to load from the cache afterwards)
  const bool set_cache = setenv("MESA_SHADER_CACHE_DISABLE", "true", 0) == 0 &&
                         std::string(std::getenv("MESA_SHADER_CACHE_DISABLE")) == "true";
  // and OpenCV's thread pool (the lens and the sensor's parallel loops would start it) is not
  // started here: the forks start their own
  const int cv_threads = cv::getNumThreads();
  cv::setNumThreads(0);
  {  // the renderer leaves its GL for the next one when it ends
    const WorldScenario s = warm_up_scene(p);
    const World w(s);
    Renderer r(s.camera, w, 0);
    CameraImage img;
    const View v{w.rover().X_WB * r.X_BC_, w.rover().X_WB};
    r.render(v, v, img, Outputs::kGroundTruth);
    r.render(v, v, img, Outputs::kColour);
  }
  if (set_cache) unsetenv("MESA_SHADER_CACHE_DISABLE");
  cv::setNumThreads(cv_threads);
  return prepared() && single_threaded_process();
}

std::unique_ptr<Renderer::Gl> Renderer::make_gl(int width, int height) {
  std::unique_ptr<Gl>& ready = prepared_gl();
  if (ready && ready->width == width && ready->height == height) {
    ready->context.make_current();
    return std::move(ready);
  }
  return std::make_unique<Gl>(width, height);
}

Renderer::Renderer(const CameraParams& p, const World& world, uint64_t seed)
    : p_(p),
      K_(Intrinsics::from(p)),
      view_(pinhole_view(K_)),
      X_BC_(camera_in_body(p)),
      gl_(make_gl(p.width_px, p.height_px)),
      info_(gl_->context.info()),
      sensor_(p, seed),
      blur_ticks_(static_cast<size_t>(std::max<long long>(
          1, std::llround(p.exposure_ms * 1e-3 * world.scenario().physics.rate_hz)))) {
  render::SceneGeometry& scene = gl_->scene;
  scene.terrain =
      render::build_terrain(world.terrain(), view_.pinhole.fx, p.lod_error_px, scene.tiles);
  scene.rocks = render::build_rocks(world, scene.tiles);
  scene.rover = render::build_mesh(world.rover_mesh(), static_cast<float>(kRoverId));
  scene.rover.vertices.clear();
  if (bake_cache_dir().empty()) {
    gl_->light = render::bake_light(p_, world, scene, gl_->bake_programs);
  } else {
    const render::BakeCache cache{bake_cache_dir(), info_};
    gl_->light = render::bake_light(p_, world, scene, gl_->bake_programs, &cache);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->passes.surface_fbo());
  glViewport(0, 0, p.width_px, p.height_px);
  glEnable(GL_DEPTH_TEST);
  glFrontFace(GL_CW);  // the view is drawn upside down (rows top first): CCW shows as CW
}

Renderer::~Renderer() {
  // The GL is left for the next renderer of this process with this frame size, when no other is
  // kept: it has its programs compiled, and destroying a context costs more than the frame's
  // objects it frees (a tenth of a short forked episode). A prepared context is one of these.
  if (!gl_ || prepared()) return;
  gl_->context.make_current();
  render::release(gl_->scene);
  glDeleteTextures(1, &gl_->light.texture);
  gl_->light = {};
  prepared_gl() = std::move(gl_);
}

bool Renderer::light_cached() const { return gl_->light.cached; }

void Renderer::render(const Eigen::Isometry3d& X_WC, const Eigen::Isometry3d& X_WB,
                      CameraImage& out) {
  const View v{X_WC, X_WB};
  render(v, v, out, Outputs::kGroundTruth);
}

void Renderer::advance(const Eigen::Isometry3d& X_WB) {
  if (p_.motion_blur_subframes <= 1) return;  // no blur: no history
  recent_.push_back({X_WB * X_BC_, X_WB});
  while (recent_.size() > blur_ticks_) recent_.pop_front();
}

void Renderer::capture(const Eigen::Isometry3d& X_WB, CameraImage& out, Outputs outputs) {
  const View now{X_WB * X_BC_, X_WB};
  render(recent_.empty() ? now : recent_.front(), now, out, outputs);
}

// Linear depth and ids of the pass-1 surface read back last.
void Renderer::read_ground_truth(CameraImage& out) const {
  const int w = p_.width_px, h = p_.height_px;
  out.depth_m.create(h, w, CV_32F);
  out.instances.create(h, w, CV_16U);
  for (int r = 0; r < h; ++r) {
    const cv::Vec2f* surface = gl_->surface.ptr<cv::Vec2f>(r);
    float* dep = out.depth_m.ptr<float>(r);
    uint16_t* id = out.instances.ptr<uint16_t>(r);
    for (int c = 0; c < w; ++c) {
      id[c] = static_cast<uint16_t>(surface[c][1]);  // the code's integer part (it is >= 0)
      dep[c] = id[c] == kSkyId ? 0.f : surface[c][0];
    }
  }
}

namespace {

// Adds the time since the last lap to a stage's sum, when timing is on (after glFinish when the
// stage was the GL's).
class StageClock {
 public:
  explicit StageClock(bool on) : on_(on), t_(now()) {}
  void lap(double& us, bool gl = false) {
    if (!on_) return;
    if (gl) glFinish();
    const auto t = now();
    us += std::chrono::duration<double, std::micro>(t - t_).count();
    t_ = t;
  }

 private:
  static std::chrono::steady_clock::time_point now() { return std::chrono::steady_clock::now(); }
  bool on_;
  std::chrono::steady_clock::time_point t_;
};

}  // namespace

// Sub-frames (motion blur), readback, the lens, radial distortion, the sensor.
void Renderer::render(const View& open, const View& close, CameraImage& out, Outputs outputs) {
  const int w = p_.width_px, h = p_.height_px;
  const bool ground_truth = outputs == Outputs::kGroundTruth;
  gl_->context.make_current();  // another renderer may have drawn last
  triangles_ = {};
  times_ = {};
  StageClock clock(timed_);
  gl_->rgba.create(h, w, CV_8UC4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  const int subframes = std::max(1, p_.motion_blur_subframes);
  if (subframes > 1) gl_->accum.create(h, w, CV_32FC4), gl_->accum.setTo(0);
  const Eigen::Quaterniond qc_open(open.X_WC.rotation()), qc_close(close.X_WC.rotation());
  const Eigen::Quaterniond qb_open(open.X_WB.rotation()), qb_close(close.X_WB.rotation());
  render::Passes& passes = gl_->passes;
  for (int s = 0; s < subframes; ++s) {
    // sub-frames spread over the exposure; the last one is the closing pose, the one whose
    // depth and ids are read
    const double a = subframes == 1 ? 1.0 : static_cast<double>(s + 1) / subframes;
    const bool last = s + 1 == subframes;
    View v;
    v.X_WC =
        Eigen::Translation3d((1 - a) * open.X_WC.translation() + a * close.X_WC.translation()) *
        qc_open.slerp(a, qc_close);
    v.X_WB =
        Eigen::Translation3d((1 - a) * open.X_WB.translation() + a * close.X_WB.translation()) *
        qb_open.slerp(a, qb_close);
    const render::DrawCounts drawn = passes.geometry(gl_->scene, p_, view_.pinhole, v.X_WC, v.X_WB);
    triangles_.terrain += drawn.terrain;
    triangles_.rocks += drawn.rocks;
    triangles_.rover += drawn.rover;
    clock.lap(times_.geometry_us, true);
    passes.shade(gl_->light, p_, view_.pinhole, v.X_WC);
    clock.lap(times_.shade_us, true);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, passes.colour_fbo());
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, gl_->rgba.data);
    if (ground_truth && last) {
      gl_->surface.create(h, w, CV_32FC2);
      glBindFramebuffer(GL_READ_FRAMEBUFFER, passes.surface_fbo());
      glReadBuffer(GL_COLOR_ATTACHMENT0);
      glReadPixels(0, 0, w, h, GL_RG, GL_FLOAT, gl_->surface.data);
    }
    if (subframes > 1) cv::accumulate(gl_->rgba, gl_->accum);
    clock.lap(times_.readback_us);
  }
  cv::Mat colour = gl_->rgba;  // CV_8UC4, or CV_32FC4 with motion blur
  if (subframes > 1) colour = gl_->accum * (1.0 / subframes);
  if (ground_truth) {  // of the closing pose
    read_ground_truth(out);
  } else {
    out.depth_m.release();
    out.instances.release();
  }
  colour = sensor_.lens(colour);  // before the sensor, in the rendered pinhole image
  clock.lap(times_.lens_us);
  const cv::Mat& map = view_.map;
  if (!map.empty()) {  // radial distortion: resample the wide pinhole render
    cv::Mat c2;
    if (colour.type() == CV_8UC4) colour.convertTo(colour, CV_32FC4);
    cv::remap(colour, c2, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    colour = c2;
    if (ground_truth) {
      cv::Mat d2, i2;
      cv::remap(out.depth_m, d2, map, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
      cv::remap(out.instances, i2, map, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_CONSTANT,
                kSkyId);
      out.depth_m = d2;
      out.instances = i2;
    }
  }
  sensor_.expose(colour, out);
  clock.lap(times_.sensor_us);
}

}  // namespace roverloop::sim
