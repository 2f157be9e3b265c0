#include "sim/render/sun_bake.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/render/shader_sources.h"

namespace roverloop::sim::render {

Eigen::Vector3f sun_direction(const CameraParams& p) {
  const double az = p.sun_azimuth_deg * M_PI / 180, el = p.sun_elevation_deg * M_PI / 180;
  return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el))
      .cast<float>();
}

Eigen::Matrix4f sun_view_projection(const Eigen::Vector3f& sun, const Box& box) {
  const Eigen::Vector3f f = -sun;  // looking along the light
  const Eigen::Vector3f right = f.cross(Eigen::Vector3f::UnitZ()).normalized();
  const Eigen::Vector3f up = right.cross(f);
  Eigen::Matrix3f R;
  R.row(0) = right;
  R.row(1) = up;
  R.row(2) = -f;
  Box lb;
  for (int c = 0; c < 8; ++c)
    lb.add(R * Eigen::Vector3f(c & 1 ? box.hi.x() : box.lo.x(), c & 2 ? box.hi.y() : box.lo.y(),
                               c & 4 ? box.hi.z() : box.lo.z()));
  Eigen::Matrix4f M = Eigen::Matrix4f::Identity();
  for (int a = 0; a < 3; ++a) {
    const float mid = 0.5f * (lb.lo[a] + lb.hi[a]), half = 0.5f * (lb.hi[a] - lb.lo[a]) + 0.01f;
    const float sign = a == 2 ? -1.f : 1.f;  // GL depth grows away from the sun
    M.block<1, 3>(a, 0) = sign * R.row(a) / half;
    M(a, 3) = -sign * mid / half;
  }
  return M;
}

float sun_sees(const std::vector<float>& depth, int size, const Eigen::Matrix4f& light_vp,
               const Eigen::Vector3f& p, float bias) {
  const Eigen::Vector4f c = light_vp * Eigen::Vector4f(p.x(), p.y(), p.z(), 1.f);
  const float x = (0.5f * c.x() + 0.5f) * size - 0.5f, y = (0.5f * c.y() + 0.5f) * size - 0.5f;
  const float z = 0.5f * c.z() + 0.5f - bias;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const float fx = x - x0, fy = y - y0;
  auto lit = [&](int i, int j) {
    i = std::clamp(i, 0, size - 1);
    j = std::clamp(j, 0, size - 1);
    return z <= depth[static_cast<size_t>(j) * size + i] ? 1.f : 0.f;
  };
  return (1 - fy) * ((1 - fx) * lit(x0, y0) + fx * lit(x0 + 1, y0)) +
         fy * ((1 - fx) * lit(x0, y0 + 1) + fx * lit(x0 + 1, y0 + 1));
}

namespace {

// The sun's depth map (ns x ns) of the terrain at full detail and the rocks: left as a bound
// comparison texture in `tex` (with its framebuffer `fbo`) and, when `read`, read back (the
// rocks' shadow factors need it; the terrain's light map samples the texture).
std::vector<float> draw_shadow_map(const SceneGeometry& scene, const Eigen::Matrix4f& light_vp,
                                   int ns, bool read, GLuint& program, GLuint& tex, GLuint& fbo) {
  if (!program) program = link(shaders::shadow_vertex, shaders::shadow_fragment);
  tex = new_texture(GL_DEPTH_COMPONENT24, ns, ns, GL_DEPTH_COMPONENT, GL_FLOAT, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, tex, 0);
  glDrawBuffer(GL_NONE);
  glReadBuffer(GL_NONE);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("renderer: the shadow-map framebuffer is incomplete");
  glViewport(0, 0, ns, ns);
  glEnable(GL_DEPTH_TEST);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.5f, 2.f);
  glUseProgram(program);
  glUniformMatrix4fv(glGetUniformLocation(program, "light_vp"), 1, GL_FALSE, light_vp.data());
  for (const GlDraw* d : {&scene.terrain, &scene.rocks}) {
    if (!d->count) continue;
    glBindVertexArray(d->vao);
    for (const Tile& t : scene.tiles) draw_range(d == &scene.terrain ? t.levels.front() : t.rocks);
  }
  glDisable(GL_POLYGON_OFFSET_FILL);
  std::vector<float> depth;
  if (!read) return depth;
  depth.resize(static_cast<size_t>(ns) * ns);
  glGetTexImage(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
  return depth;
}

// The terrain's light map: Lambert x shadow at each texel's ground point, seen from above.
LightMap draw_light_map(const CameraParams& p, const Terrain& terrain, const SceneGeometry& scene,
                        const Eigen::Vector3f& sun, const Eigen::Matrix4f& light_vp, GLuint& bake,
                        GLuint shadow_tex) {
  const int nl = p.light_map_px;
  GLuint bake_fbo = 0;
  LightMap lm;
  lm.texture = texture_target(GL_R8, nl, bake_fbo);
  const float half = static_cast<float>(terrain.half_size());
  Eigen::Matrix4f top = Eigen::Matrix4f::Identity();  // world xy in [-half, half]^2 -> clip
  top(0, 0) = top(1, 1) = 1 / half;
  lm.xy = Eigen::Vector4f(0.5f / half, 0.5f / half, 0.5f, 0.5f);
  if (!bake) bake = link(shaders::bake_vertex, shaders::bake_fragment);
  glViewport(0, 0, nl, nl);
  glDisable(GL_DEPTH_TEST);
  glClearColor(1, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  glUseProgram(bake);
  glUniformMatrix4fv(glGetUniformLocation(bake, "top_view"), 1, GL_FALSE, top.data());
  glUniformMatrix4fv(glGetUniformLocation(bake, "light_vp"), 1, GL_FALSE, light_vp.data());
  glUniform3f(glGetUniformLocation(bake, "sun_dir"), sun.x(), sun.y(), sun.z());
  glUniform1i(glGetUniformLocation(bake, "use_shadow"), p.shadow_map_px > 0);
  glUniform1i(glGetUniformLocation(bake, "shadow_map"), 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, shadow_tex);
  glBindVertexArray(scene.terrain.vao);
  for (const Tile& t : scene.tiles) draw_range(t.levels.front());
  // mip levels: the shading pass filters the light map over each pixel's footprint
  glBindTexture(GL_TEXTURE_2D, lm.texture);
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glFinish();
  glDeleteFramebuffers(1, &bake_fbo);
  return lm;
}

// Rock vertices: the shadow map's verdict a little off the face (away from its own depth) and
// never below the ground (a buried vertex would darken the visible face above it).
void shade_rocks(const std::vector<float>& shadow_depth, int ns, const Eigen::Matrix4f& light_vp,
                 const Terrain& terrain, GlDraw& rocks) {
  std::vector<float>& v = rocks.vertices;
  const float bias = 0.0004f, lift = 0.01f;
  for (size_t i = 0; i < v.size(); i += kFloatsPerVertex) {
    Eigen::Vector3f q = Eigen::Vector3f(v[i], v[i + 1], v[i + 2]) +
                        lift * Eigen::Vector3f(v[i + 3], v[i + 4], v[i + 5]);
    q.z() = std::max(q.z(), static_cast<float>(terrain.height(q.x(), q.y())) + lift);
    v[i + 7] = sun_sees(shadow_depth, ns, light_vp, q, bias);
  }
  glBindBuffer(GL_ARRAY_BUFFER, rocks.vbo);
  glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data());
}

// The light map's mip levels and the rocks' shadow factors as the cache keeps them.
BakedLight read_back(const LightMap& lm, const GlDraw& rocks, bool rocks_shaded) {
  BakedLight b;
  b.xy = lm.xy;
  glBindTexture(GL_TEXTURE_2D, lm.texture);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  for (int level = 0;; ++level) {
    GLint w = 0, h = 0;
    glGetTexLevelParameteriv(GL_TEXTURE_2D, level, GL_TEXTURE_WIDTH, &w);
    glGetTexLevelParameteriv(GL_TEXTURE_2D, level, GL_TEXTURE_HEIGHT, &h);
    if (w <= 0 || h <= 0) break;
    BakedLight::Level& l = b.levels.emplace_back();
    l.width = w;
    l.height = h;
    l.texels.resize(static_cast<size_t>(w) * h);
    glGetTexImage(GL_TEXTURE_2D, level, GL_RED, GL_UNSIGNED_BYTE, l.texels.data());
    if (w == 1 && h == 1) break;
  }
  if (rocks_shaded)
    for (size_t i = 0; i < rocks.vertices.size(); i += kFloatsPerVertex)
      b.rock_shadow.push_back(rocks.vertices[i + 7]);
  return b;
}

// Whether a cached bake fits this scene: the light map's size and one factor per rock vertex
// (or none, when the bake left the rocks lit).
bool fits(const BakedLight& b, const CameraParams& p, const GlDraw& rocks, bool rocks_shaded) {
  return b.levels.front().width == p.light_map_px && b.levels.front().height == p.light_map_px &&
         b.rock_shadow.size() == (rocks_shaded ? rocks.vertices.size() / kFloatsPerVertex : 0);
}

// The cached light on the GPU: the light map's levels as baked, the rocks' factors in their
// vertex buffer.
LightMap upload(const BakedLight& b, GlDraw& rocks) {
  LightMap lm;
  lm.xy = b.xy;
  lm.cached = true;
  glActiveTexture(GL_TEXTURE0);
  glGenTextures(1, &lm.texture);  // as new_texture's, but filled once, level by level
  glBindTexture(GL_TEXTURE_2D, lm.texture);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  for (size_t level = 0; level < b.levels.size(); ++level) {
    const BakedLight::Level& l = b.levels[level];
    glTexImage2D(GL_TEXTURE_2D, static_cast<GLint>(level), GL_R8, l.width, l.height, 0, GL_RED,
                 GL_UNSIGNED_BYTE, l.texels.data());
  }
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  if (!b.rock_shadow.empty()) {
    std::vector<float>& v = rocks.vertices;
    for (size_t i = 0, k = 0; i < v.size(); i += kFloatsPerVertex, ++k) v[i + 7] = b.rock_shadow[k];
    glBindBuffer(GL_ARRAY_BUFFER, rocks.vbo);
    glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(v.size() * sizeof(float)),
                    v.data());
  }
  return lm;
}

}  // namespace

LightMap bake_light(const CameraParams& p, const World& world, SceneGeometry& scene,
                    BakePrograms& programs, const BakeCache* cache) {
  const int ns = p.shadow_map_px;
  const bool rocks_shaded = ns > 0 && scene.rocks.count > 0;
  const auto free_vertices = [&scene] {
    for (GlDraw* d : {&scene.terrain, &scene.rocks}) {
      d->vertices.clear();
      d->vertices.shrink_to_fit();
    }
  };
  uint64_t key = 0;
  if (cache) {
    key = bake_key(p, world.terrain(), scene, cache->gl_info);
    const std::optional<BakedLight> b = load_baked_light(cache->dir, key);
    if (b && fits(*b, p, scene.rocks, rocks_shaded)) {
      const LightMap lm = upload(*b, scene.rocks);
      free_vertices();
      return lm;
    }
  }
  const Eigen::Vector3f sun = sun_direction(p);
  Box all;
  for (const Tile& t : scene.tiles) all.add(t.box.lo), all.add(t.box.hi);
  const Eigen::Matrix4f light_vp = sun_view_projection(sun, all);
  GLuint shadow_tex = 0, shadow_fbo = 0;
  std::vector<float> shadow_depth;
  if (ns > 0)
    shadow_depth =
        draw_shadow_map(scene, light_vp, ns, rocks_shaded, programs.shadow, shadow_tex, shadow_fbo);
  const LightMap lm =
      draw_light_map(p, world.terrain(), scene, sun, light_vp, programs.light, shadow_tex);
  if (shadow_tex) {
    glDeleteFramebuffers(1, &shadow_fbo);
    glDeleteTextures(1, &shadow_tex);
  }
  if (rocks_shaded) shade_rocks(shadow_depth, ns, light_vp, world.terrain(), scene.rocks);
  if (cache) {
    save_baked_light(cache->dir, key, read_back(lm, scene.rocks, rocks_shaded), cache->keep);
    glBindTexture(GL_TEXTURE_2D, lm.texture);
  }
  free_vertices();
  return lm;
}

}  // namespace roverloop::sim::render
