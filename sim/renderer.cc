#include "sim/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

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
  render::SceneGeometry scene;
  render::LightMap light;
  cv::Mat rgba;     // CV_8UC4, top row first (the view is drawn upside down)
  cv::Mat surface;  // CV_32FC2 pass 1's surface (ground truth), top row first
  cv::Mat accum;    // CV_32FC4 sub-frame colour sum (motion blur)
  Gl(int w, int h) : context(w, h), passes(w, h) {}
};

Renderer::Renderer(const CameraParams& p, const World& world, uint64_t seed)
    : p_(p),
      K_(Intrinsics::from(p)),
      view_(pinhole_view(K_)),
      X_BC_(camera_in_body(p)),
      gl_(std::make_unique<Gl>(p.width_px, p.height_px)),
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
    gl_->light = render::bake_light(p_, world, scene);
  } else {
    const render::BakeCache cache{bake_cache_dir(), info_};
    gl_->light = render::bake_light(p_, world, scene, &cache);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->passes.surface_fbo());
  glViewport(0, 0, p.width_px, p.height_px);
  glEnable(GL_DEPTH_TEST);
  glFrontFace(GL_CW);  // the view is drawn upside down (rows top first): CCW shows as CW
}

Renderer::~Renderer() = default;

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
