#include "sim/renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

namespace roverloop::sim {

Intrinsics Intrinsics::from(const CameraParams& p) {
  const double f = 0.5 * p.width_px / std::tan(0.5 * p.hfov_deg * M_PI / 180.0);
  return {f,    f,   0.5 * (p.width_px - 1), 0.5 * (p.height_px - 1), p.width_px, p.height_px,
          p.k1, p.k2};
}

Eigen::Vector2d Intrinsics::project(const Eigen::Vector3d& pc) const {
  const double x = pc.x() / pc.z(), y = pc.y() / pc.z(), r2 = x * x + y * y;
  const double d = 1 + k1 * r2 + k2 * r2 * r2;
  return {fx * x * d + cx, fy * y * d + cy};
}

cv::Mat Intrinsics::rays() const {
  cv::Mat m(height, width, CV_32FC2);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const double xd = (u - cx) / fx, yd = (v - cy) / fy;
      double x = xd, y = yd;
      for (int it = 0; it < 20 && (k1 != 0 || k2 != 0); ++it) {  // fixed-point undistortion
        const double r2 = x * x + y * y;
        const double d = 1 + k1 * r2 + k2 * r2 * r2;
        x = xd / d;
        y = yd / d;
      }
      m.at<cv::Vec2f>(v, u) = cv::Vec2f(static_cast<float>(x), static_cast<float>(y));
    }
  return m;
}

Eigen::Isometry3d camera_in_body(const CameraParams& p) {
  const double t = p.tilt_deg * M_PI / 180.0;
  Eigen::Matrix3d R;  // columns: camera x (right), y (down), z (forward) in the body frame
  R.col(2) = Eigen::Vector3d(std::cos(t), 0, -std::sin(t));
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = R.col(2).cross(R.col(0));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = Eigen::Vector3d(p.mount_x_m, p.mount_y_m, p.mount_z_m);
  return X;
}

namespace {

// The camera view is drawn in two passes. llvmpipe shades in 4x4-pixel blocks, so the many
// small terrain triangles would each pay for whole blocks of the costly regolith shader:
// 1. geometry: terrain, rocks and the rover with a cheap shader into a surface texture: per
//    pixel the rocks' baked light, the material, the depth along the optical axis and the id
//    (which is also the ground truth, read back when asked for);
// 2. shading: one full-screen triangle shades every pixel once from the surface (the world point
//    is rebuilt from the depth) and the terrain's light map; the sky is drawn there too.
// The sun light is baked at start: a light map (Lambert x shadow, sampled at the world xy) for
// the terrain and a per-vertex shadow factor for the rocks.
const char* kTerrainVertex = R"(
layout(location = 0) in vec3 position;
layout(location = 2) in float coarse_z;    // the next coarser level's height here
layout(location = 3) in float morph_from;  // distance (m) where the morph into it starts
uniform mat4 view_projection;  // world -> GL clip
uniform vec3 eye;
uniform float morph_span;      // the morph ends at morph_from * (1 + morph_span)
void main() {
  float m = clamp((distance(position, eye) - morph_from) / (morph_from * morph_span), 0.0, 1.0);
  gl_Position = view_projection * vec4(position.xy, mix(position.z, coarse_z, m), 1.0);
})";

const char* kObjectVertex = R"(
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in float instance;
layout(location = 3) in float shade;  // baked shadow factor: 1 lit, 0 in another rock's shadow
uniform mat4 model;
uniform mat4 view_projection;
uniform vec3 sun_dir;
out float light;  // Lambert x shadow
flat out float id;
void main() {
  vec4 w = model * vec4(position, 1.0);
  light = max(dot(mat3(model) * normal, sun_dir), 0.0) * shade;
  id = instance;
  gl_Position = view_projection * w;
})";

// pass 1: (light, material, depth along the optical axis, id); gl_FragCoord.w is 1 / depth
const char* kSurfaceFragment = R"(
#ifndef TERRAIN
in float light;
flat in float id;
uniform float material;
#endif
layout(location = 0) out vec4 surface;
void main() {
#ifdef TERRAIN
  surface = vec4(0.0, 0.0, 1.0 / gl_FragCoord.w, 0.0);
#else
  surface = vec4(light, material, 1.0 / gl_FragCoord.w, id);
#endif
})";

// pass 2: a triangle that covers the view
const char* kShadeVertex = R"(
void main() {
  vec2 corner = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;
  gl_Position = vec4(corner, 0.0, 1.0);
})";

// regolith and rock look: multi-scale value noise on the world position, pebbles, the baked sun
// light, sky ambient, dust haze; the sky from the zenith colour to the dusty horizon.
// Band-limited like a camera that integrates light over each pixel: every texture component is
// faded to its mean where the pixel's footprint no longer resolves it (docs/camera.md), so the
// far ground is smooth instead of shimmering from frame to frame.
const char* kShadeFragment = R"(
uniform sampler2D surface;
uniform sampler2D light_map;
uniform vec4 light_map_xy;  // world xy -> texture coordinates: scale xy, offset xy
uniform float light_map_px; // its side in texels
uniform mat3 ray_of_pixel;  // (u, v, 1) -> the world ray through pixel (u, v), camera z = 1
uniform float pixel_rad;    // one pixel's angle (1 / fx)
uniform vec3 eye;
uniform vec3 sun_dir;
uniform vec3 albedo[3];     // by material
uniform vec3 zenith;
uniform vec3 horizon;       // also the colour the haze fades to
uniform float haze;
uniform vec2 fade;          // a component fades out as its cells shrink from fade.x to fade.y px
layout(location = 0) out vec4 colour;
// 2-D value noise on the world position projected along a slant (so that the vertical faces of
// rocks are textured too): four hashes per octave instead of a 3-D noise's eight
float hash(vec2 p) { p = fract(p * vec2(0.3183099, 0.3678794) + 0.1); p *= 17.0;
  return fract(p.x * p.y * (p.x + p.y)); }
float vnoise(vec2 x) {
  vec2 i = floor(x); vec2 f = fract(x); f = f * f * (3.0 - 2.0 * f);
  return mix(mix(hash(i), hash(i + vec2(1, 0)), f.x), mix(hash(i + vec2(0, 1)), hash(i + vec2(1, 1)), f.x), f.y);
}
// how much of a component with cells of `cell` (m) survives a footprint of w (m): 1 while a cell
// spans fade.x pixels or more, 0 under fade.y
float keep(float cell, float w) { return smoothstep(fade.y, fade.x, cell / w); }
// One layer of pebbles: in some cells of side `cell` (a share `density`), a dome of radius
// 0.12-0.24 cell, lit on its sunward side, dark on the other, with a shadow on the ground beyond
// it. Returns the factor on the direct light; 1 where there is no pebble or it is not resolved.
float pebbles(vec2 q, float cell, float density, float w, float salt) {
  float k = keep(2.0 * 0.12 * cell, w);
  if (k <= 0.0) return 1.0;
  vec2 c = floor(q / cell) + salt;
  if (hash(c) > density) return 1.0;
  float r = 0.12 + 0.12 * hash(c + 5.3);
  vec2 d = fract(q / cell) - (0.3 + 0.4 * vec2(hash(c + 11.1), hash(c + 23.7)));
  float e = w / cell;  // the footprint in cell units: edges are smoothed over it
  float rr = length(d);
  float inside = smoothstep(r + 0.5 * e, r - 0.5 * e, rr);
  vec3 n = vec3(d / r, sqrt(max(0.0, 1.0 - dot(d, d) / (r * r))));
  float lit = max(dot(normalize(n), sun_dir), 0.0) / max(sun_dir.z, 0.05);
  vec2 away = normalize(sun_dir.xy + 1e-6) * r * 0.7 * length(sun_dir.xy) / max(sun_dir.z, 0.05);
  float shadow = smoothstep(r + 0.5 * e, r - 0.5 * e, length(d + away)) * (1.0 - inside);
  return mix(1.0, mix(1.0 - 0.5 * shadow, lit, inside), k);
}
void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec4 s = texelFetch(surface, px, 0);
  vec3 ray = ray_of_pixel * vec3(gl_FragCoord.xy - 0.5, 1.0);
  if (s.g < 0.0) {  // the sky's material
    float up = max(0.0, ray.z / length(ray));
    colour = vec4(mix(zenith, horizon, exp(-up / 0.2)) / 255.0, 1.0);
    return;
  }
  vec3 world_pos = eye + s.b * ray;
  int material = int(s.g + 0.5);
  vec2 q = world_pos.xy + world_pos.z * vec2(0.61, 0.37);
  // the pixel's footprint on the texture (m): the longer of its two screen steps, at most what a
  // surface seen at 3 degrees would give (a step across an edge is not a footprint)
  float along = s.b * length(ray) * pixel_rad;
  float wa = length(dFdx(q)), wb = length(dFdy(q));
  float w = min(sqrt(wa * wb), 20.0 * along);
  w = max(w, along);
  float light = material == 0
      ? textureLod(light_map, world_pos.xy * light_map_xy.xy + light_map_xy.zw,
                   max(0.0, log2(w * light_map_xy.x * light_map_px))).r
      : s.r;
  // octaves an octave apart from 50 cm down to 4 mm cells, each faded where the pixel does not
  // resolve it: at every distance some texture lies at the scale of a few pixels
  float t = 0.5, cell = 0.5, amp = 0.3;
  for (int i = 0; i < 7; ++i) {
    float k = keep(cell, w);
    if (k > 0.0) t += amp * k * (vnoise(q / cell + float(i) * 7.3) - 0.5);
    cell *= 0.5;
    amp *= 0.82;
  }
  float direct = 1.0;
  if (material == 0) direct = pebbles(q, 0.10, 0.08, w, 0.0) * pebbles(q, 0.04, 0.25, w, 17.0);
  vec3 a = albedo[material] * (0.65 + 0.7 * t);
  vec3 c = a * (0.25 * horizon / 200.0 + 1.1 * light * direct) * 255.0;
  float fog = 1.0 - exp(-haze * distance(world_pos, eye) / 100.0);
  colour = vec4(mix(c, horizon, fog) / 255.0, 1.0);
})";

// the sun's view for the baked shadow map: depth only
const char* kShadowVertex = R"(
layout(location = 0) in vec3 position;
uniform mat4 light_vp;
void main() { gl_Position = light_vp * vec4(position, 1.0); })";
const char* kShadowFragment = R"(
void main() {})";

// the terrain's light map, drawn once from above: Lambert x the shadow map's verdict
const char* kBakeVertex = R"(
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
uniform mat4 top_view;  // world xy -> the light map
out vec3 world_pos;
out vec3 world_normal;
void main() {
  world_pos = position;
  world_normal = normal;
  gl_Position = top_view * vec4(position.xy, 0.0, 1.0);
})";
const char* kBakeFragment = R"(
in vec3 world_pos;
in vec3 world_normal;
uniform vec3 sun_dir;
uniform int use_shadow;
uniform mat4 light_vp;
uniform sampler2DShadow shadow_map;
layout(location = 0) out vec4 light;
void main() {
  float l = max(dot(normalize(world_normal), sun_dir), 0.0);
  if (use_shadow != 0 && l > 0.0) {
    vec3 sc = (light_vp * vec4(world_pos, 1.0)).xyz * 0.5 + 0.5;
    l *= texture(shadow_map, vec3(sc.xy, sc.z - 0.0004));
  }
  light = vec4(l, 0.0, 0.0, 1.0);
})";

GLuint compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("renderer: shader does not compile: ") + log);
  }
  return s;
}

// Compiles and links a program from GLSL bodies, each prefixed with the version and `defines`.
GLuint link(const char* vs, const char* fs, const std::string& defines = "") {
  const std::string head = "#version 330 core\n" + defines;
  const GLuint prog = glCreateProgram();
  const GLuint v = compile(GL_VERTEX_SHADER, (head + vs).c_str());
  const GLuint f = compile(GL_FRAGMENT_SHADER, (head + fs).c_str());
  glAttachShader(prog, v);
  glAttachShader(prog, f);
  glLinkProgram(prog);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(prog, GL_LINK_STATUS, &ok);
  if (!ok) throw std::runtime_error("renderer: shader program does not link");
  return prog;
}

Eigen::Matrix4f to_gl(const Eigen::Isometry3d& X) { return X.matrix().cast<float>(); }

// DOMAIN.md 3: butterscotch sky at the zenith; lighter and dustier towards the horizon, which is
// also the colour the haze fades the ground to
const Eigen::Vector3f kZenith(200.f, 160.f, 120.f);
const Eigen::Vector3f kHorizon(222.f, 188.f, 150.f);

struct Box {
  Eigen::Vector3f lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
  void add(const Eigen::Vector3f& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  bool empty() const { return lo.x() > hi.x(); }
};

struct Range {  // a run of indices in an element buffer
  size_t first = 0;
  GLsizei count = 0;
};

// A square of terrain cells with its index runs at strides 1, 2, 4, ... (each run carries
// skirts along its edges so that neighbours at other strides leave no cracks) and the rocks
// whose centre lies on it.
struct Tile {
  Box box;                           // terrain and its rocks
  std::vector<Range> levels;         // by stride 1, 2, 4, ...
  std::vector<float> level_error;    // by stride: largest height gap to the full grid (m)
  std::vector<float> switch_m;       // by stride: drawn from this distance of the nearest point
  Range rocks;                       // sorted by decreasing diameter
  Range coarse;                      // the same rocks, coarse stand-ins, in the same order
  std::vector<float> diameters;      // of those rocks
  std::vector<GLsizei> ends;         // index count up to and including each rock
  std::vector<GLsizei> coarse_ends;  // the same in `coarse`
};

struct GlDraw {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei count = 0;
  std::vector<float> vertices;  // kept for the rocks, whose shadow factors are set after baking
};

constexpr int kTileCells = 16;
constexpr float kSkirtMargin = 0.02f;   // m, skirt depth beyond the gap it covers
constexpr float kMorphFraction = 0.3f;  // a terrain level morphs into the next one over the
                                        // last 30 % of the distance before it switches
constexpr int kFloatsPerVertex = 8;     // position, normal, then id and shadow factor (rocks,
                                        // rover) or coarser height and morph start (terrain)
// materials in the surface texture: index into the shading pass's albedos
constexpr int kMaterialTerrain = 0, kMaterialRock = 1, kMaterialRover = 2;
constexpr float kMaterialSky = -1.f;
constexpr float kAlbedo[9] = {
    0.655f, 0.427f, 0.353f,  // DOMAIN.md 3: soil (167, 109, 90)
    0.373f, 0.341f, 0.357f,  // DOMAIN.md 3: rock (95, 87, 91)
    0.8f,   0.8f,   0.78f,   // the rover's white paint
};

// A linked program and its uniform locations, looked up once.
struct Program {
  GLuint id = 0;
  std::map<std::string, GLint> uniforms;
  GLint operator()(const char* name) {
    auto it = uniforms.find(name);
    if (it == uniforms.end()) it = uniforms.emplace(name, glGetUniformLocation(id, name)).first;
    return it->second;
  }
};

}  // namespace

struct Renderer::Gl {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> default_buffer;
  GLuint fbo = 0, surface_tex = 0, depth_rb = 0;       // pass 1
  GLuint shade_fbo = 0, colour_rb = 0, empty_vao = 0;  // pass 2
  GLuint light_map = 0;
  Program terrain_program, object_program;  // pass 1
  Program shade_program;                    // pass 2
  Eigen::Vector4f light_map_xy;
  GlDraw terrain, rocks, rover;
  std::vector<Tile> tiles;
  std::vector<std::pair<float, const Tile*>> shown;  // visible tiles by distance, this view
  std::vector<GLsizei> batch_counts;                 // index runs to draw in one call
  std::vector<const void*> batch_offsets;
  cv::Mat rgba;                       // CV_8UC4, top row first (the view is drawn upside down)
  cv::Mat surface;                    // CV_32FC4 pass 1's surface (ground truth), top row first
  cv::Mat accum;                      // CV_32FC4 sub-frame colour sum (motion blur)
  cv::Mat blurred;                    // colour after the lens blur
  std::vector<float> normal_table;    // 65536 standard normal draws (sensor noise)
  std::vector<float> sigma_of_level;  // noise sigma (grey) by signal level 0..255
};

namespace {

GlDraw upload(std::vector<float> v, const std::vector<uint32_t>& idx) {
  GlDraw d;
  glGenVertexArrays(1, &d.vao);
  glBindVertexArray(d.vao);
  glGenBuffers(1, &d.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, d.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(),
               GL_STATIC_DRAW);
  glGenBuffers(1, &d.ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, d.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * sizeof(uint32_t)),
               idx.data(), GL_STATIC_DRAW);
  const int sizes[] = {3, 3, 1, 1};
  size_t offset = 0;
  for (GLuint a = 0; a < 4; ++a) {
    glEnableVertexAttribArray(a);
    glVertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, kFloatsPerVertex * sizeof(float),
                          reinterpret_cast<void*>(offset * sizeof(float)));
    offset += static_cast<size_t>(sizes[a]);
  }
  d.count = static_cast<GLsizei>(idx.size());
  d.vertices = std::move(v);
  return d;
}

void push_vertex(std::vector<float>& v, const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                 float id) {
  v.insert(v.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z(), id, 1.f});
}

// Sample positions i0, i0 + s, ... up to and including i1.
std::vector<int> samples(int i0, int i1, int s) {
  std::vector<int> out;
  for (int i = i0; i < i1; i += s) out.push_back(i);
  out.push_back(i1);
  return out;
}

// The terrain as tiles with levels of detail (strides 1, 2, 4, ...) in one vertex buffer and one
// index buffer. Each level of a tile has vertices of its own, which carry the height of the next
// coarser level at their place and the distance at which they start to morph into it: a tile
// that switches level has already taken the coarser shape, so nothing pops (the navigator would
// see a jump as flow). Levels switch where their height error projects to lod_error_px.
GlDraw build_terrain(const Terrain& t, double fx, double lod_error_px, std::vector<Tile>& tiles) {
  const Mesh full = t.mesh(1);
  const int n = t.samples();
  auto grid = [&](int i, int j) { return static_cast<size_t>(j) * n + i; };
  auto z = [&](int i, int j) { return full.vertices[grid(i, j)].z(); };
  std::vector<float> v;
  std::vector<uint32_t> idx;
  const int cells = n - 1, per_side = (cells + kTileCells - 1) / kTileCells;
  for (int tj = 0; tj < per_side; ++tj)
    for (int ti = 0; ti < per_side; ++ti) {
      Tile tile;
      const int i0 = ti * kTileCells, i1 = std::min(cells, i0 + kTileCells);
      const int j0 = tj * kTileCells, j1 = std::min(cells, j0 + kTileCells);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) tile.box.add(full.vertices[grid(i, j)]);
      std::vector<std::vector<int>> xs, ys;  // sample columns and rows by level
      for (int s = 1;; s *= 2) {
        xs.push_back(samples(i0, i1, s));
        ys.push_back(samples(j0, j1, s));
        if (s >= std::max(i1 - i0, j1 - j0)) break;
      }
      const size_t levels = xs.size();
      // level k's surface at grid point (i, j): its cell's two triangles (diagonal p-d)
      auto surface = [&](size_t k, int i, int j) {
        const auto a = std::upper_bound(xs[k].begin(), xs[k].end() - 1, i) - xs[k].begin() - 1;
        const auto b = std::upper_bound(ys[k].begin(), ys[k].end() - 1, j) - ys[k].begin() - 1;
        const int x0 = xs[k][a], x1 = xs[k][a + 1], y0 = ys[k][b], y1 = ys[k][b + 1];
        const float u = static_cast<float>(i - x0) / static_cast<float>(x1 - x0);
        const float w = static_cast<float>(j - y0) / static_cast<float>(y1 - y0);
        const float zp = z(x0, y0), zq = z(x1, y0), zc = z(x0, y1), zd = z(x1, y1);
        return u >= w ? zp + u * (zq - zp) + w * (zd - zq) : zp + w * (zc - zp) + u * (zd - zc);
      };
      // each level's largest height gap to the full grid, made to grow by 1 / (1 - morph)
      // per level so that a level has finished morphing before the next one morphs
      tile.level_error.assign(levels, 0.f);
      for (size_t k = 1; k < levels; ++k) {
        float e = 0;
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i) e = std::max(e, std::abs(z(i, j) - surface(k, i, j)));
        tile.level_error[k] = std::max(e, tile.level_error[k - 1] / (1 - kMorphFraction));
      }
      auto switch_m = [&](size_t k) {  // distance from which level k is drawn
        return k < levels && lod_error_px > 0
                   ? static_cast<float>(tile.level_error[k] * fx / lod_error_px)
                   : std::numeric_limits<float>::max();
      };
      float deepest = 0;
      for (size_t k = 0; k < levels; ++k) {
        Range r{idx.size(), 0};
        const float morph_from = (1 - kMorphFraction) * switch_m(k + 1);
        auto vertex = [&](int i, int j, float drop) {  // drop: below the surface (skirts)
          const uint32_t id = static_cast<uint32_t>(v.size() / kFloatsPerVertex);
          const Eigen::Vector3f& p = full.vertices[grid(i, j)];
          const Eigen::Vector3f& nrm = full.normals[grid(i, j)];
          const float coarse = k + 1 < levels ? surface(k + 1, i, j) : p.z();
          v.insert(v.end(), {p.x(), p.y(), p.z() - drop, nrm.x(), nrm.y(), nrm.z(), coarse - drop,
                             morph_from});
          return id;
        };
        const std::vector<int>&X = xs[k], &Y = ys[k];
        const uint32_t base = static_cast<uint32_t>(v.size() / kFloatsPerVertex);
        for (int y : Y)
          for (int x : X) vertex(x, y, 0.f);
        auto at = [&](size_t a, size_t b) {
          return base + static_cast<uint32_t>(b * X.size() + a);
        };
        for (size_t b = 0; b + 1 < Y.size(); ++b)
          for (size_t a = 0; a + 1 < X.size(); ++a) {
            const uint32_t p = at(a, b), q = at(a + 1, b), c = at(a, b + 1), d = at(a + 1, b + 1);
            idx.insert(idx.end(), {p, q, d, p, d, c});
          }
        // skirts: each edge segment hangs a vertical strip below the surface, deep enough to
        // cover the gap to a neighbour drawn at another level. A crack is only ever seen from
        // outside the tile whose skirt fills it, so skirts face outwards (the view culls back
        // faces): walking an edge along +x or +y, the tile is on the left of north and west
        const float depth = 2 * tile.level_error[std::min(k + 1, levels - 1)] + kSkirtMargin;
        deepest = std::max(deepest, depth);
        auto skirt = [&](bool along_x, size_t fixed, bool outward) {
          const size_t len = along_x ? X.size() : Y.size();
          for (size_t e = 0; e + 1 < len; ++e) {
            const size_t a0 = along_x ? e : fixed, b0 = along_x ? fixed : e;
            const size_t a1 = along_x ? e + 1 : fixed, b1 = along_x ? fixed : e + 1;
            const uint32_t a = at(a0, b0), b = at(a1, b1);
            const uint32_t a_low = vertex(X[a0], Y[b0], depth);
            const uint32_t b_low = vertex(X[a1], Y[b1], depth);
            if (outward)
              idx.insert(idx.end(), {a, b, b_low, a, b_low, a_low});
            else
              idx.insert(idx.end(), {a, b_low, b, a, a_low, b_low});
          }
        };
        skirt(true, 0, false);              // south
        skirt(true, Y.size() - 1, true);    // north
        skirt(false, 0, true);              // west
        skirt(false, X.size() - 1, false);  // east
        r.count = static_cast<GLsizei>(idx.size() - r.first);
        tile.levels.push_back(r);
        tile.switch_m.push_back(switch_m(k));
      }
      tile.box.lo.z() -= deepest;
      tiles.push_back(tile);
    }
  return upload(v, idx);
}

// All rocks in one buffer (ids per vertex), sorted by the tile under their centre.
GlDraw build_rocks(const World& world, std::vector<Tile>& tiles) {
  const Terrain& t = world.terrain();
  const int cells = t.samples() - 1, per_side = (cells + kTileCells - 1) / kTileCells;
  auto tile_of = [&](double x, double y) {
    auto cell = [&](double c) {
      return std::clamp(static_cast<int>((c + t.half_size()) / t.spacing()) / kTileCells, 0,
                        per_side - 1);
    };
    return cell(y) * per_side + cell(x);
  };
  std::vector<std::vector<const Rock*>> by_tile(tiles.size());
  for (const Rock& r : world.rocks()) by_tile[tile_of(r.base.x(), r.base.y())].push_back(&r);
  for (auto& rocks : by_tile)
    std::stable_sort(rocks.begin(), rocks.end(),
                     [](const Rock* a, const Rock* b) { return a->diameter_m > b->diameter_m; });
  std::vector<float> v;
  std::vector<uint32_t> idx;
  auto add = [&](const Rock& r, const Mesh& rock_frame, Tile& tile) {
    Mesh m;
    append_transformed(m, rock_frame, world.rock_pose(r).cast<float>());
    const uint32_t base = static_cast<uint32_t>(v.size() / kFloatsPerVertex);
    for (size_t i = 0; i < m.vertices.size(); ++i) {
      push_vertex(v, m.vertices[i], m.normals[i], static_cast<float>(r.id));
      tile.box.add(m.vertices[i]);
    }
    for (uint32_t i : m.indices) idx.push_back(base + i);
  };
  for (size_t k = 0; k < tiles.size(); ++k) {
    Tile& tile = tiles[k];
    tile.rocks.first = idx.size();
    for (const Rock* r : by_tile[k]) {
      add(*r, r->mesh, tile);
      tile.diameters.push_back(static_cast<float>(r->diameter_m));
      tile.ends.push_back(static_cast<GLsizei>(idx.size() - tile.rocks.first));
    }
    tile.rocks.count = static_cast<GLsizei>(idx.size() - tile.rocks.first);
    tile.coarse.first = idx.size();
    for (const Rock* r : by_tile[k]) {
      add(*r, coarse_rock_mesh(*r), tile);
      tile.coarse_ends.push_back(static_cast<GLsizei>(idx.size() - tile.coarse.first));
    }
    tile.coarse.count = static_cast<GLsizei>(idx.size() - tile.coarse.first);
  }
  if (idx.empty()) return {};
  return upload(v, idx);
}

GlDraw build_mesh(const Mesh& m, float id) {
  std::vector<float> v;
  for (size_t i = 0; i < m.vertices.size(); ++i)
    push_vertex(v, m.vertices[i], i < m.normals.size() ? m.normals[i] : Eigen::Vector3f(0, 0, 1),
                id);
  return upload(v, m.indices);
}

Eigen::Vector3f sun_direction(const CameraParams& p) {
  const double az = p.sun_azimuth_deg * M_PI / 180, el = p.sun_elevation_deg * M_PI / 180;
  return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el))
      .cast<float>();
}

// An orthographic view from the sun that holds `box`; maps to GL clip space.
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

// The fraction of a 2x2 texel footprint of the sun's depth map that sees `p` (bilinear
// percentage-closer filtering, as sampler2DShadow with GL_LINEAR does).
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

void draw_range(const Range& r) {
  if (r.count)
    glDrawElements(GL_TRIANGLES, r.count, GL_UNSIGNED_INT,
                   reinterpret_cast<void*>(r.first * sizeof(uint32_t)));
}

// An empty w x h texture, bound, filtered by `filter` and clamped at its edges.
GLuint new_texture(GLenum internal, int w, int h, GLenum format, GLenum type, GLint filter) {
  GLuint tex;
  glGenTextures(1, &tex);
  glBindTexture(GL_TEXTURE_2D, tex);
  glTexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(internal), w, h, 0, format, type, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return tex;
}

// A colour texture with a framebuffer around it, for the passes drawn once at start.
GLuint texture_target(GLenum format, int size, GLuint& fbo) {
  const GLuint tex = new_texture(format, size, size, GL_RED, GL_UNSIGNED_BYTE, GL_LINEAR);
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("renderer: a start-up framebuffer is incomplete");
  return tex;
}

}  // namespace

Renderer::Renderer(const CameraParams& p, const World& world, uint64_t seed)
    : p_(p), K_(Intrinsics::from(p)), Kr_(K_), gl_(std::make_unique<Gl>()), noise_(seed) {
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  gl_->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!gl_->ctx)
    throw std::runtime_error(
        "renderer: OSMesa could not create an OpenGL 3.3 core context (install libosmesa6 from "
        "Mesa 20 or newer: apt-get install libosmesa6)");
  gl_->default_buffer.resize(static_cast<size_t>(p.width_px) * p.height_px * 4);
  if (!OSMesaMakeCurrent(gl_->ctx, gl_->default_buffer.data(), GL_UNSIGNED_BYTE, p.width_px,
                         p.height_px))
    throw std::runtime_error("renderer: OSMesaMakeCurrent failed");
  info_ = std::string(reinterpret_cast<const char*>(glGetString(GL_VENDOR))) + " / " +
          reinterpret_cast<const char*>(glGetString(GL_RENDERER)) + " / " +
          reinterpret_cast<const char*>(glGetString(GL_VERSION));
  gl_->terrain_program.id = link(kTerrainVertex, kSurfaceFragment, "#define TERRAIN\n");
  gl_->object_program.id = link(kObjectVertex, kSurfaceFragment);
  gl_->shade_program.id = link(kShadeVertex, kShadeFragment);
  glGenVertexArrays(1, &gl_->empty_vao);  // the full-screen triangle has no vertex buffer
  std::normal_distribution<float> normal(0.f, 1.f);
  gl_->normal_table.resize(65536);
  for (float& z : gl_->normal_table) z = normal(noise_);
  for (int level = 0; level < 256; ++level)
    gl_->sigma_of_level.push_back(static_cast<float>(
        std::sqrt(p.read_noise_grey * p.read_noise_grey +
                  (p.electrons_per_grey > 0 ? level / p.electrons_per_grey : 0.0))));

  // distortion: render a pinhole view wide enough to hold every distorted pixel's ray, then
  // remap; map_ gives each output pixel its position in the rendered image
  if (p.k1 != 0 || p.k2 != 0) {
    Kr_.k1 = Kr_.k2 = 0;
    const cv::Mat rays = K_.rays();
    double reach = 0;  // largest |x| / x_max, |y| / y_max over the output's rays
    for (int v = 0; v < K_.height; ++v)
      for (int u = 0; u < K_.width; ++u) {
        const cv::Vec2f r = rays.at<cv::Vec2f>(v, u);
        reach = std::max({reach, std::abs(r[0]) * K_.fx / (K_.cx + 0.5),
                          std::abs(r[1]) * K_.fy / (K_.cy + 0.5)});
      }
    Kr_.fx = K_.fx / std::max(1.0, reach);
    Kr_.fy = K_.fy / std::max(1.0, reach);
    map_.create(K_.height, K_.width, CV_32FC2);
    for (int v = 0; v < K_.height; ++v)
      for (int u = 0; u < K_.width; ++u) {
        const cv::Vec2f r = rays.at<cv::Vec2f>(v, u);
        map_.at<cv::Vec2f>(v, u) = cv::Vec2f(static_cast<float>(Kr_.fx * r[0] + Kr_.cx),
                                             static_cast<float>(Kr_.fy * r[1] + Kr_.cy));
      }
  }

  // off-screen framebuffers. Pass 1: the surface texture and a depth buffer; pass 2: colour
  auto rb = [&](GLenum format, GLenum attach) {
    GLuint r;
    glGenRenderbuffers(1, &r);
    glBindRenderbuffer(GL_RENDERBUFFER, r);
    glRenderbufferStorage(GL_RENDERBUFFER, format, p.width_px, p.height_px);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, attach, GL_RENDERBUFFER, r);
    return r;
  };
  glGenFramebuffers(1, &gl_->fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->fbo);
  gl_->surface_tex =
      new_texture(GL_RGBA32F, p.width_px, p.height_px, GL_RGBA, GL_FLOAT, GL_NEAREST);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, gl_->surface_tex, 0);
  gl_->depth_rb = rb(GL_DEPTH_COMPONENT24, GL_DEPTH_ATTACHMENT);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("renderer: the off-screen framebuffer is incomplete");
  glGenFramebuffers(1, &gl_->shade_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->shade_fbo);
  gl_->colour_rb = rb(GL_RGBA8, GL_COLOR_ATTACHMENT0);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("renderer: the off-screen framebuffer is incomplete");

  gl_->terrain = build_terrain(world.terrain(), Kr_.fx, p.lod_error_px, gl_->tiles);
  gl_->terrain.vertices.clear();
  gl_->rocks = build_rocks(world, gl_->tiles);
  gl_->rover = build_mesh(world.rover_mesh(), static_cast<float>(kRoverId));
  gl_->rover.vertices.clear();
  bake_light(world);
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->fbo);
  glViewport(0, 0, p.width_px, p.height_px);
  glEnable(GL_DEPTH_TEST);
  glFrontFace(GL_CW);  // the view is drawn upside down (rows top first): CCW shows as CW
}

// The sun's light on the static world, computed once: a shadow map from the sun (terrain and
// rocks), then the terrain's light map drawn from above, and each rock vertex's shadow factor.
void Renderer::bake_light(const World& world) {
  const Eigen::Vector3f sun = sun_direction(p_);
  Box all;
  for (const Tile& t : gl_->tiles) all.add(t.box.lo), all.add(t.box.hi);
  const Eigen::Matrix4f light_vp = sun_view_projection(sun, all);
  const int ns = p_.shadow_map_px;
  GLuint shadow_tex = 0, shadow_fbo = 0;
  std::vector<float> shadow_depth;
  if (ns > 0) {
    const GLuint program = link(kShadowVertex, kShadowFragment);
    shadow_tex = new_texture(GL_DEPTH_COMPONENT24, ns, ns, GL_DEPTH_COMPONENT, GL_FLOAT, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    glGenFramebuffers(1, &shadow_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadow_tex, 0);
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
    for (const GlDraw* d : {&gl_->terrain, &gl_->rocks}) {
      if (!d->count) continue;
      glBindVertexArray(d->vao);
      for (const Tile& t : gl_->tiles) draw_range(d == &gl_->terrain ? t.levels.front() : t.rocks);
    }
    glDisable(GL_POLYGON_OFFSET_FILL);
    glDeleteProgram(program);
    shadow_depth.resize(static_cast<size_t>(ns) * ns);
    glGetTexImage(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT, GL_FLOAT, shadow_depth.data());
  }

  // the terrain's light map: Lambert x shadow at each texel's ground point, seen from above
  const Terrain& terrain = world.terrain();
  const int nl = p_.light_map_px;
  GLuint bake_fbo = 0;
  gl_->light_map = texture_target(GL_R8, nl, bake_fbo);
  const float half = static_cast<float>(terrain.half_size());
  Eigen::Matrix4f top = Eigen::Matrix4f::Identity();  // world xy in [-half, half]^2 -> clip
  top(0, 0) = top(1, 1) = 1 / half;
  gl_->light_map_xy = Eigen::Vector4f(0.5f / half, 0.5f / half, 0.5f, 0.5f);
  const GLuint bake = link(kBakeVertex, kBakeFragment);
  glViewport(0, 0, nl, nl);
  glDisable(GL_DEPTH_TEST);
  glClearColor(1, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  glUseProgram(bake);
  glUniformMatrix4fv(glGetUniformLocation(bake, "top_view"), 1, GL_FALSE, top.data());
  glUniformMatrix4fv(glGetUniformLocation(bake, "light_vp"), 1, GL_FALSE, light_vp.data());
  glUniform3f(glGetUniformLocation(bake, "sun_dir"), sun.x(), sun.y(), sun.z());
  glUniform1i(glGetUniformLocation(bake, "use_shadow"), ns > 0);
  glUniform1i(glGetUniformLocation(bake, "shadow_map"), 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, shadow_tex);
  glBindVertexArray(gl_->terrain.vao);
  for (const Tile& t : gl_->tiles) draw_range(t.levels.front());
  // mip levels: the shading pass filters the light map over each pixel's footprint
  glBindTexture(GL_TEXTURE_2D, gl_->light_map);
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glFinish();
  glDeleteProgram(bake);
  glDeleteFramebuffers(1, &bake_fbo);
  if (shadow_tex) {
    glDeleteFramebuffers(1, &shadow_fbo);
    glDeleteTextures(1, &shadow_tex);
  }

  // rock vertices: the shadow map's verdict a little off the face (away from its own depth) and
  // never below the ground (a buried vertex would darken the visible face above it)
  if (ns > 0 && gl_->rocks.count) {
    std::vector<float>& v = gl_->rocks.vertices;
    const float bias = 0.0004f, lift = 0.01f;
    for (size_t i = 0; i < v.size(); i += kFloatsPerVertex) {
      Eigen::Vector3f q = Eigen::Vector3f(v[i], v[i + 1], v[i + 2]) +
                          lift * Eigen::Vector3f(v[i + 3], v[i + 4], v[i + 5]);
      q.z() = std::max(q.z(), static_cast<float>(terrain.height(q.x(), q.y())) + lift);
      v[i + 7] = sun_sees(shadow_depth, ns, light_vp, q, bias);
    }
    glBindBuffer(GL_ARRAY_BUFFER, gl_->rocks.vbo);
    glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(v.size() * sizeof(float)),
                    v.data());
  }
  gl_->rocks.vertices.clear();
  gl_->rocks.vertices.shrink_to_fit();
}

Renderer::~Renderer() {
  if (gl_ && gl_->ctx) OSMesaDestroyContext(gl_->ctx);
}

void Renderer::draw_scene(const View& view_pose) {
  const int w = p_.width_px, h = p_.height_px;
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->fbo);
  const float sky[4] = {0.f, kMaterialSky, 0.f, static_cast<float>(kSkyId)};
  glClearBufferfv(GL_COLOR, 0, sky);
  glClear(GL_DEPTH_BUFFER_BIT);

  // view: world -> OpenCV camera -> GL camera (y and z flipped); projection from intrinsics,
  // with image rows top first (GL's y flipped once more), so readback needs no flip
  const Eigen::Isometry3d X_CW = view_pose.X_WC.inverse();
  Eigen::Matrix4f cv2gl = Eigen::Matrix4f::Identity();
  cv2gl(1, 1) = cv2gl(2, 2) = -1;
  const float n = static_cast<float>(p_.near_m), f = static_cast<float>(p_.far_m);
  Eigen::Matrix4f P = Eigen::Matrix4f::Zero();
  P(0, 0) = static_cast<float>(2 * Kr_.fx / w);
  P(0, 2) = static_cast<float>(1 - 2 * (Kr_.cx + 0.5) / w);
  P(1, 1) = static_cast<float>(-2 * Kr_.fy / h);
  P(1, 2) = static_cast<float>(1 - 2 * (Kr_.cy + 0.5) / h);
  P(2, 2) = -(f + n) / (f - n);
  P(2, 3) = -2 * f * n / (f - n);
  P(3, 2) = -1;
  const Eigen::Matrix4f view_projection = P * cv2gl * to_gl(X_CW);
  const Eigen::Vector3f sun = sun_direction(p_);
  const Eigen::Vector3f eye = view_pose.X_WC.translation().cast<float>();
  auto common = [&](Program& prog, const GlDraw& d, const Eigen::Matrix4f* model, int material) {
    glUseProgram(prog.id);
    glUniformMatrix4fv(prog("view_projection"), 1, GL_FALSE, view_projection.data());
    if (model) {
      glUniformMatrix4fv(prog("model"), 1, GL_FALSE, model->data());
      glUniform3f(prog("sun_dir"), sun.x(), sun.y(), sun.z());
      glUniform1f(prog("material"), static_cast<float>(material));
    }
    glBindVertexArray(d.vao);
  };
  // index runs are gathered and drawn by one glMultiDrawElements per buffer: a draw call
  // costs llvmpipe microseconds, and a frame has hundreds of tiles
  std::vector<GLsizei>& counts = gl_->batch_counts;
  std::vector<const void*>& offsets = gl_->batch_offsets;
  auto draw = [&](const Range& r, size_t& counter) {
    if (!r.count) return;
    counts.push_back(r.count);
    offsets.push_back(reinterpret_cast<const void*>(r.first * sizeof(uint32_t)));
    counter += static_cast<size_t>(r.count) / 3;
  };
  auto flush = [&] {
    if (!counts.empty())
      glMultiDrawElements(GL_TRIANGLES, counts.data(), GL_UNSIGNED_INT, offsets.data(),
                          static_cast<GLsizei>(counts.size()));
    counts.clear();
    offsets.clear();
  };

  // cull tiles outside the view frustum (in the OpenCV camera frame), pick each visible tile's
  // stride from its distance: the coarsest whose height error projects under lod_error_px
  const Eigen::Matrix3f R = X_CW.linear().cast<float>();
  const Eigen::Vector3f t = X_CW.translation().cast<float>();
  const float xl = static_cast<float>((-0.5 - Kr_.cx) / Kr_.fx);
  const float xr = static_cast<float>((w - 0.5 - Kr_.cx) / Kr_.fx);
  const float yt = static_cast<float>((-0.5 - Kr_.cy) / Kr_.fy);
  const float yb = static_cast<float>((h - 0.5 - Kr_.cy) / Kr_.fy);
  auto visible = [&](const Box& b) {
    bool out[6] = {true, true, true, true, true, true};
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3f q =
          R * Eigen::Vector3f(c & 1 ? b.hi.x() : b.lo.x(), c & 2 ? b.hi.y() : b.lo.y(),
                              c & 4 ? b.hi.z() : b.lo.z()) +
          t;
      out[0] &= q.z() < n;
      out[1] &= q.z() > f;
      out[2] &= q.x() < xl * q.z();
      out[3] &= q.x() > xr * q.z();
      out[4] &= q.y() < yt * q.z();
      out[5] &= q.y() > yb * q.z();
    }
    return !(out[0] || out[1] || out[2] || out[3] || out[4] || out[5]);
  };
  // visible tiles, nearest first (the depth test then rejects hidden fragments early)
  auto& shown = gl_->shown;
  shown.clear();
  for (const Tile& tile : gl_->tiles)
    if (visible(tile.box)) {
      const Eigen::Vector3f nearest = eye.cwiseMax(tile.box.lo).cwiseMin(tile.box.hi);
      shown.push_back({std::max((nearest - eye).norm(), 1e-3f), &tile});
    }
  std::sort(shown.begin(), shown.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  const float fx = static_cast<float>(Kr_.fx);
  const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();
  glEnable(GL_CULL_FACE);
  if (gl_->rocks.count) {
    // rocks first: they hide terrain. By their projected size at the tile's nearest point:
    // full detail, a coarse stand-in under rock_coarse_px, left out under rock_min_px
    common(gl_->object_program, gl_->rocks, &identity, kMaterialRock);
    for (const auto& [d, tile] : shown) {
      // how many of the tile's rocks project over px (the bindings captured by copy: Clang 14
      // cannot capture structured bindings)
      auto rocks_over = [&, d = d, tile = tile](double px) {
        const float d_min = static_cast<float>(px) * d / fx;
        return static_cast<size_t>(std::partition_point(tile->diameters.begin(),
                                                        tile->diameters.end(),
                                                        [&](float dia) { return dia >= d_min; }) -
                                   tile->diameters.begin());
      };
      const size_t n_drawn = rocks_over(p_.rock_min_px);
      const size_t n_full = std::min(n_drawn, rocks_over(p_.rock_coarse_px));
      if (n_full) draw({tile->rocks.first, tile->ends[n_full - 1]}, triangles_.rocks);
      if (n_drawn > n_full) {
        const GLsizei from = n_full ? tile->coarse_ends[n_full - 1] : 0;
        draw(
            {tile->coarse.first + static_cast<size_t>(from), tile->coarse_ends[n_drawn - 1] - from},
            triangles_.rocks);
      }
    }
    flush();
  }
  Program& tp = gl_->terrain_program;
  common(tp, gl_->terrain, nullptr, kMaterialTerrain);
  glUniform3f(tp("eye"), eye.x(), eye.y(), eye.z());
  glUniform1f(tp("morph_span"), kMorphFraction / (1 - kMorphFraction));
  for (const auto& [d, tile] : shown) {
    size_t level = 0;
    while (level + 1 < tile->levels.size() && tile->switch_m[level + 1] <= d) ++level;
    draw(tile->levels[level], triangles_.terrain);
  }
  flush();
  glDisable(GL_CULL_FACE);  // the rover's mesh comes from a file: no winding is promised
  const Eigen::Matrix4f X_WB = to_gl(view_pose.X_WB);
  common(gl_->object_program, gl_->rover, &X_WB, kMaterialRover);
  draw({0, gl_->rover.count}, triangles_.rover);
  flush();

  // pass 2: shade every pixel once
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->shade_fbo);
  glDisable(GL_DEPTH_TEST);
  Program& sp = gl_->shade_program;
  glUseProgram(sp.id);
  const GLuint textures[] = {gl_->surface_tex, gl_->light_map};
  const char* samplers[] = {"surface", "light_map"};
  for (int i = 0; i < 2; ++i) {
    glActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(i));
    glBindTexture(GL_TEXTURE_2D, textures[i]);
    glUniform1i(sp(samplers[i]), i);
  }
  const Eigen::Vector4f& lm = gl_->light_map_xy;
  glUniform4f(sp("light_map_xy"), lm.x(), lm.y(), lm.z(), lm.w());
  glUniform1f(sp("light_map_px"), static_cast<float>(p_.light_map_px));
  glUniform1f(sp("pixel_rad"), static_cast<float>(1 / Kr_.fx));
  glUniform3f(sp("sun_dir"), sun.x(), sun.y(), sun.z());
  glUniform2f(sp("fade"), static_cast<float>(p_.texture_fade_start_px),
              static_cast<float>(p_.texture_fade_end_px));
  Eigen::Matrix3f K_inv = Eigen::Matrix3f::Identity();  // pixel -> camera ray with z = 1
  K_inv(0, 0) = static_cast<float>(1 / Kr_.fx);
  K_inv(1, 1) = static_cast<float>(1 / Kr_.fy);
  K_inv(0, 2) = static_cast<float>(-Kr_.cx / Kr_.fx);
  K_inv(1, 2) = static_cast<float>(-Kr_.cy / Kr_.fy);
  const Eigen::Matrix3f ray_of_pixel = view_pose.X_WC.linear().cast<float>() * K_inv;
  glUniformMatrix3fv(sp("ray_of_pixel"), 1, GL_FALSE, ray_of_pixel.data());
  glUniform3f(sp("eye"), eye.x(), eye.y(), eye.z());
  glUniform3fv(sp("albedo"), 3, kAlbedo);
  glUniform3f(sp("zenith"), kZenith.x(), kZenith.y(), kZenith.z());
  glUniform3f(sp("horizon"), kHorizon.x(), kHorizon.y(), kHorizon.z());
  glUniform1f(sp("haze"), static_cast<float>(p_.haze_optical_depth));
  glBindVertexArray(gl_->empty_vao);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glEnable(GL_DEPTH_TEST);
}

void Renderer::render(const Eigen::Isometry3d& X_WC, const Eigen::Isometry3d& X_WB,
                      CameraImage& out) {
  const View v{X_WC, X_WB};
  render(v, v, out, Outputs::kGroundTruth);
}

namespace {

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace

void Renderer::render(const View& open, const View& close, CameraImage& out, Outputs outputs) {
  const int w = p_.width_px, h = p_.height_px;
  const bool ground_truth = outputs == Outputs::kGroundTruth;
  if (OSMesaGetCurrentContext() != gl_->ctx)  // another renderer drew last
    OSMesaMakeCurrent(gl_->ctx, gl_->default_buffer.data(), GL_UNSIGNED_BYTE, w, h);
  triangles_ = {};
  gl_->rgba.create(h, w, CV_8UC4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  const int subframes = std::max(1, p_.motion_blur_subframes);
  if (subframes > 1) gl_->accum.create(h, w, CV_32FC4), gl_->accum.setTo(0);
  const Eigen::Quaterniond qc_open(open.X_WC.rotation()), qc_close(close.X_WC.rotation());
  const Eigen::Quaterniond qb_open(open.X_WB.rotation()), qb_close(close.X_WB.rotation());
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
    draw_scene(v);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->shade_fbo);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, gl_->rgba.data);
    if (ground_truth && last) {
      gl_->surface.create(h, w, CV_32FC4);
      glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->fbo);
      glReadBuffer(GL_COLOR_ATTACHMENT0);
      glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, gl_->surface.data);
    }
    if (subframes > 1) cv::accumulate(gl_->rgba, gl_->accum);
  }
  cv::Mat colour = gl_->rgba;  // CV_8UC4, or CV_32FC4 with motion blur
  if (subframes > 1) colour = gl_->accum * (1.0 / subframes);
  if (ground_truth) {  // linear depth and ids of the closing pose
    out.depth_m.create(h, w, CV_32F);
    out.instances.create(h, w, CV_16U);
    for (int r = 0; r < h; ++r) {
      const cv::Vec4f* surface = gl_->surface.ptr<cv::Vec4f>(r);
      float* dep = out.depth_m.ptr<float>(r);
      uint16_t* id = out.instances.ptr<uint16_t>(r);
      for (int c = 0; c < w; ++c) {
        id[c] = static_cast<uint16_t>(std::lround(surface[c][3]));
        dep[c] = id[c] == kSkyId ? 0.f : surface[c][2];
      }
    }
  } else {
    out.depth_m.release();
    out.instances.release();
  }
  if (p_.psf_sigma_px > 0) {  // the lens: a Gaussian point-spread function, before the sensor
    cv::GaussianBlur(colour, gl_->blurred, cv::Size(), p_.psf_sigma_px, p_.psf_sigma_px,
                     cv::BORDER_REPLICATE);
    colour = gl_->blurred;
  }
  if (!map_.empty()) {  // radial distortion: resample the wide pinhole render
    cv::Mat c2;
    if (colour.type() == CV_8UC4) colour.convertTo(colour, CV_32FC4);
    cv::remap(colour, c2, map_, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    colour = c2;
    if (ground_truth) {
      cv::Mat d2, i2;
      cv::remap(out.depth_m, d2, map_, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
      cv::remap(out.instances, i2, map_, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_CONSTANT,
                kSkyId);
      out.depth_m = d2;
      out.instances = i2;
    }
  }
  if (colour.depth() == CV_8U)
    sensor(colour.ptr<unsigned char>(), colour.channels(), out);
  else
    sensor(colour.ptr<float>(), colour.channels(), out);
}

// Sensor: gain, shot noise (Poisson, as a Gaussian of variance signal / e-per-grey) and read
// noise, one draw per channel, quantised to 8 bits; then the grey frame. Standard normal draws
// come from a table filled by the seeded generator at start, indexed by 16 bits of a hash of
// (this frame's key from the generator, pixel): one hash gives a pixel's three draws.
template <class T>
void Renderer::sensor(const T* colour, int channels, CameraImage& out) {
  const int w = p_.width_px, h = p_.height_px;
  out.rgb.create(h, w, CV_8UC3);
  out.gray.create(h, w, CV_8UC1);
  const bool noisy = p_.read_noise_grey > 0 || p_.electrons_per_grey > 0;
  const float gain = static_cast<float>(p_.gain);
  const uint64_t key = noise_();
  const float* table = gl_->normal_table.data();
  const float* sigma = gl_->sigma_of_level.data();
  for (int r = 0; r < h; ++r) {
    const T* src = colour + static_cast<size_t>(r) * w * channels;
    unsigned char* dst = out.rgb.ptr<unsigned char>(r);
    unsigned char* grey = out.gray.ptr<unsigned char>(r);
    for (int c = 0; c < w; ++c) {
      uint64_t bits = noisy ? splitmix64(key + static_cast<uint64_t>(r) * w + c) : 0;
      int q[3];
      for (int k = 0; k < 3; ++k) {
        float v = static_cast<float>(src[channels * c + k]) * gain;
        if (noisy) {
          const int level = std::clamp(static_cast<int>(v), 0, 255);
          v += sigma[level] * table[bits & 0xffff];
          bits >>= 16;
        }
        q[k] = static_cast<int>(std::clamp(v, 0.f, 255.f) + 0.5f);
        dst[3 * c + k] = static_cast<unsigned char>(q[k]);
      }
      // ITU-R BT.601 luma in 14-bit fixed point, as cv::COLOR_RGB2GRAY
      grey[c] = static_cast<unsigned char>((4899 * q[0] + 9617 * q[1] + 1868 * q[2] + 8192) >> 14);
    }
  }
}

}  // namespace roverloop::sim
