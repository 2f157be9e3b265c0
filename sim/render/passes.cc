#include "sim/render/passes.h"

#include <algorithm>
#include <stdexcept>

#include "sim/camera_image.h"
#include "sim/render/rock_draw.h"
#include "sim/render/shader_sources.h"
#include "sim/render/terrain_lod.h"

namespace roverloop::sim::render {

namespace {

// docs/domain.md section 3: butterscotch sky at the zenith; lighter and dustier towards the
// horizon, which is also the colour the haze fades the ground to
const Eigen::Vector3f kZenith(200.f, 160.f, 120.f);
const Eigen::Vector3f kHorizon(222.f, 188.f, 150.f);
constexpr float kAlbedo[9] = {
    0.655f, 0.427f, 0.353f,  // docs/domain.md section 3: soil (167, 109, 90)
    0.373f, 0.341f, 0.357f,  // docs/domain.md section 3: rock (95, 87, 91)
    0.8f,   0.8f,   0.78f,   // the rover's white paint
};

// world -> OpenCV camera -> GL camera (y and z flipped) -> GL clip, the projection from the
// intrinsics with image rows top first (GL's y flipped once more)
Eigen::Matrix4f view_projection(const Intrinsics& K, const CameraParams& p,
                                const Eigen::Isometry3d& X_CW) {
  const int w = p.width_px, h = p.height_px;
  Eigen::Matrix4f cv2gl = Eigen::Matrix4f::Identity();
  cv2gl(1, 1) = cv2gl(2, 2) = -1;
  const float n = static_cast<float>(p.near_m), f = static_cast<float>(p.far_m);
  Eigen::Matrix4f P = Eigen::Matrix4f::Zero();
  P(0, 0) = static_cast<float>(2 * K.fx / w);
  P(0, 2) = static_cast<float>(1 - 2 * (K.cx + 0.5) / w);
  P(1, 1) = static_cast<float>(-2 * K.fy / h);
  P(1, 2) = static_cast<float>(1 - 2 * (K.cy + 0.5) / h);
  P(2, 2) = -(f + n) / (f - n);
  P(2, 3) = -2 * f * n / (f - n);
  P(3, 2) = -1;
  return P * cv2gl * to_gl(X_CW);
}

// The view frustum in the OpenCV camera frame: a box is out when all its corners lie beyond one
// of the six planes.
struct Frustum {
  Eigen::Matrix3f R;  // world -> camera
  Eigen::Vector3f t;
  float near, far, xl, xr, yt, yb;  // x / z and y / z at the image edges

  Frustum(const Intrinsics& K, const CameraParams& p, const Eigen::Isometry3d& X_CW)
      : R(X_CW.linear().cast<float>()),
        t(X_CW.translation().cast<float>()),
        near(static_cast<float>(p.near_m)),
        far(static_cast<float>(p.far_m)),
        xl(static_cast<float>((-0.5 - K.cx) / K.fx)),
        xr(static_cast<float>((p.width_px - 0.5 - K.cx) / K.fx)),
        yt(static_cast<float>((-0.5 - K.cy) / K.fy)),
        yb(static_cast<float>((p.height_px - 0.5 - K.cy) / K.fy)) {}

  bool sees(const Box& b) const {
    bool out[6] = {true, true, true, true, true, true};
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3f q =
          R * Eigen::Vector3f(c & 1 ? b.hi.x() : b.lo.x(), c & 2 ? b.hi.y() : b.lo.y(),
                              c & 4 ? b.hi.z() : b.lo.z()) +
          t;
      out[0] &= q.z() < near;
      out[1] &= q.z() > far;
      out[2] &= q.x() < xl * q.z();
      out[3] &= q.x() > xr * q.z();
      out[4] &= q.y() < yt * q.z();
      out[5] &= q.y() > yb * q.z();
    }
    return !(out[0] || out[1] || out[2] || out[3] || out[4] || out[5]);
  }
};

// Index runs gathered and drawn by one glMultiDrawElements per buffer: a draw call costs
// llvmpipe microseconds, and a frame has hundreds of tiles.
class Batch {
 public:
  Batch(std::vector<GLsizei>& counts, std::vector<const void*>& offsets)
      : counts_(counts), offsets_(offsets) {}
  void add(const Range& r, size_t& triangles) {
    if (!r.count) return;
    counts_.push_back(r.count);
    offsets_.push_back(reinterpret_cast<const void*>(r.first * sizeof(uint32_t)));
    triangles += static_cast<size_t>(r.count) / 3;
  }
  void flush() {
    if (!counts_.empty())
      glMultiDrawElements(GL_TRIANGLES, counts_.data(), GL_UNSIGNED_INT, offsets_.data(),
                          static_cast<GLsizei>(counts_.size()));
    counts_.clear();
    offsets_.clear();
  }

 private:
  std::vector<GLsizei>& counts_;
  std::vector<const void*>& offsets_;
};

// A pass-1 program in use with its view; `model` (objects only) also sets the sun.
void use(Program& prog, const GlDraw& d, const Eigen::Matrix4f& view_projection,
         const Eigen::Matrix4f* model, const Eigen::Vector3f& sun) {
  glUseProgram(prog.id);
  glUniformMatrix4fv(prog("view_projection"), 1, GL_FALSE, view_projection.data());
  if (model) {
    glUniformMatrix4fv(prog("model"), 1, GL_FALSE, model->data());
    glUniform3f(prog("sun_dir"), sun.x(), sun.y(), sun.z());
  }
  glBindVertexArray(d.vao);
}

}  // namespace

Passes::Passes(int width, int height) {
  terrain_program_.id =
      link(shaders::terrain_vertex, shaders::surface_fragment, "#define TERRAIN\n");
  object_program_.id = link(shaders::object_vertex, shaders::surface_fragment);
  shade_program_.id = link(shaders::shade_vertex, shaders::shade_fragment);
  sky_program_.id = link(shaders::shade_vertex, shaders::shade_fragment, "#define SKY\n");
  glGenVertexArrays(1, &empty_vao_);

  // off-screen framebuffers. Pass 1: the surface texture and a depth buffer; pass 2: colour
  auto rb = [&](GLenum format, GLenum attach) {
    GLuint r;
    glGenRenderbuffers(1, &r);
    glBindRenderbuffer(GL_RENDERBUFFER, r);
    glRenderbufferStorage(GL_RENDERBUFFER, format, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, attach, GL_RENDERBUFFER, r);
    return r;
  };
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  surface_tex_ = new_texture(GL_RG32F, width, height, GL_RG, GL_FLOAT, GL_NEAREST);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, surface_tex_, 0);
  depth_rb_ = rb(GL_DEPTH_COMPONENT32F, GL_DEPTH_ATTACHMENT);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("renderer: the off-screen framebuffer is incomplete");
  glGenFramebuffers(1, &shade_fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, shade_fbo_);
  colour_rb_ = rb(GL_RGBA8, GL_COLOR_ATTACHMENT0);
  // pass 1's depth, read (not written) by pass 2's depth test
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("renderer: the off-screen framebuffer is incomplete");
}

DrawCounts Passes::geometry(const SceneGeometry& scene, const CameraParams& p, const Intrinsics& K,
                            const Eigen::Isometry3d& X_WC, const Eigen::Isometry3d& X_WB) {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  const float sky[4] = {0.f, static_cast<float>(kSkyId), 0.f, 0.f};  // (depth, code)
  glClearBufferfv(GL_COLOR, 0, sky);
  glClear(GL_DEPTH_BUFFER_BIT);
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  const Eigen::Matrix4f vp = view_projection(K, p, X_CW);
  const Eigen::Vector3f sun = sun_direction(p);
  const Eigen::Vector3f eye = X_WC.translation().cast<float>();
  DrawCounts counts;
  Batch batch(batch_counts_, batch_offsets_);

  // visible tiles, nearest first (the depth test then rejects hidden fragments early)
  const Frustum frustum(K, p, X_CW);
  shown_.clear();
  for (const Tile& tile : scene.tiles)
    if (frustum.sees(tile.box)) {
      const Eigen::Vector3f nearest = eye.cwiseMax(tile.box.lo).cwiseMin(tile.box.hi);
      shown_.push_back({std::max((nearest - eye).norm(), 1e-3f), &tile});
    }
  std::sort(shown_.begin(), shown_.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  const float fx = static_cast<float>(K.fx);
  const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();
  glEnable(GL_CULL_FACE);
  if (scene.rocks.count) {  // rocks first: they hide terrain
    use(object_program_, scene.rocks, vp, &identity, sun);
    for (const auto& [d, tile] : shown_) {
      const RockRuns runs = rocks_to_draw(*tile, d, fx, p.rock_min_px, p.rock_coarse_px);
      batch.add(runs.full, counts.rocks);
      batch.add(runs.coarse, counts.rocks);
    }
    batch.flush();
  }
  Program& tp = terrain_program_;
  use(tp, scene.terrain, vp, nullptr, sun);
  glUniform3f(tp("eye"), eye.x(), eye.y(), eye.z());
  glUniform1f(tp("morph_span"), kMorphFraction / (1 - kMorphFraction));
  for (const auto& [d, tile] : shown_)
    batch.add(tile->levels[terrain_level(*tile, d)], counts.terrain);
  batch.flush();
  glDisable(GL_CULL_FACE);  // the rover's mesh comes from a file: no winding is promised
  const Eigen::Matrix4f model = to_gl(X_WB);
  use(object_program_, scene.rover, vp, &model, sun);
  batch.add({0, scene.rover.count}, counts.rover);
  batch.flush();
  return counts;
}

void Passes::shade(const LightMap& light, const CameraParams& p, const Intrinsics& K,
                   const Eigen::Isometry3d& X_WC) {
  const Eigen::Vector3f sun = sun_direction(p);
  const Eigen::Vector3f eye = X_WC.translation().cast<float>();
  glBindFramebuffer(GL_FRAMEBUFFER, shade_fbo_);
  // The full-screen triangle lies at the far depth: the ground's pixels pass GL_GREATER and the
  // sky's (left at the cleared depth 1) GL_LEQUAL, so llvmpipe's early depth test skips whole
  // blocks of sky in the costly ground shader, and the sky gets a program of its own.
  glDepthMask(GL_FALSE);
  glDepthFunc(GL_GREATER);
  Program& sp = shade_program_;
  glUseProgram(sp.id);
  const GLuint textures[] = {surface_tex_, light.texture};
  const char* samplers[] = {"surface", "light_map"};
  for (int i = 0; i < 2; ++i) {
    glActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(i));
    glBindTexture(GL_TEXTURE_2D, textures[i]);
    glUniform1i(sp(samplers[i]), i);
  }
  const Eigen::Vector4f& lm = light.xy;
  glUniform4f(sp("light_map_xy"), lm.x(), lm.y(), lm.z(), lm.w());
  glUniform1f(sp("rover_id"), static_cast<float>(kRoverId));
  glUniform1f(sp("light_map_px"), static_cast<float>(p.light_map_px));
  glUniform1f(sp("pixel_rad"), static_cast<float>(1 / K.fx));
  glUniform3f(sp("sun_dir"), sun.x(), sun.y(), sun.z());
  // the pebbles' sun: a dome's light against the flat ground's, and its shadow's offset (per
  // unit of radius) away from the sun, 0.7 of the shadow a sphere would cast on flat ground
  const float sun_z = std::max(sun.z(), 0.05f);
  const Eigen::Vector2f away = (sun.head<2>() + Eigen::Vector2f::Constant(1e-6f)).normalized() *
                               0.7f * sun.head<2>().norm() / sun_z;
  glUniform1f(sp("sun_lit"), 1 / sun_z);
  glUniform2f(sp("sun_away"), away.x(), away.y());
  glUniform2f(sp("fade"), static_cast<float>(p.texture_fade_start_px),
              static_cast<float>(p.texture_fade_end_px));
  glUniform1f(sp("fade_per_px"),
              static_cast<float>(1 / (p.texture_fade_start_px - p.texture_fade_end_px)));
  Eigen::Matrix3f K_inv = Eigen::Matrix3f::Identity();  // pixel -> camera ray with z = 1
  K_inv(0, 0) = static_cast<float>(1 / K.fx);
  K_inv(1, 1) = static_cast<float>(1 / K.fy);
  K_inv(0, 2) = static_cast<float>(-K.cx / K.fx);
  K_inv(1, 2) = static_cast<float>(-K.cy / K.fy);
  const Eigen::Matrix3f ray_of_pixel = X_WC.linear().cast<float>() * K_inv;
  glUniformMatrix3fv(sp("ray_of_pixel"), 1, GL_FALSE, ray_of_pixel.data());
  glUniform3f(sp("eye"), eye.x(), eye.y(), eye.z());
  glUniform3fv(sp("albedo"), 3, kAlbedo);
  glUniform3f(sp("horizon"), kHorizon.x(), kHorizon.y(), kHorizon.z());
  glUniform1f(sp("haze"), static_cast<float>(p.haze_optical_depth));
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);

  Program& sky = sky_program_;
  glUseProgram(sky.id);
  glDepthFunc(GL_LEQUAL);
  glUniformMatrix3fv(sky("ray_of_pixel"), 1, GL_FALSE, ray_of_pixel.data());
  glUniform3f(sky("zenith"), kZenith.x(), kZenith.y(), kZenith.z());
  glUniform3f(sky("horizon"), kHorizon.x(), kHorizon.y(), kHorizon.z());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
}

}  // namespace roverloop::sim::render
