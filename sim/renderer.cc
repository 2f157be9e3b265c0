#include "sim/renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace roverloop::sim {

Intrinsics Intrinsics::from(const CameraParams& p) {
  const double f = 0.5 * p.width_px / std::tan(0.5 * p.hfov_deg * M_PI / 180.0);
  return {f, f, 0.5 * (p.width_px - 1), 0.5 * (p.height_px - 1), p.width_px, p.height_px};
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

const char* kVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in float instance;
uniform mat4 model;
uniform mat4 view;        // world -> GL camera
uniform mat4 projection;
out vec3 world_pos;
out vec3 world_normal;
out float view_depth;
flat out float id;
void main() {
  vec4 w = model * vec4(position, 1.0);
  world_pos = w.xyz;
  world_normal = mat3(model) * normal;
  vec4 v = view * w;
  view_depth = -v.z;
  id = instance;
  gl_Position = projection * v;
})";

// regolith and rock look: multi-scale value noise on the world position, pebbles, Lambert sun,
// sky ambient, dust haze; outputs colour and (linear depth, id)
const char* kFragment = R"(#version 330 core
in vec3 world_pos;
in vec3 world_normal;
in float view_depth;
flat in float id;
uniform vec3 albedo;
uniform vec3 sun_dir;
uniform vec3 sky;
uniform float haze;
uniform vec3 eye;
layout(location = 0) out vec4 colour;
layout(location = 1) out vec2 depth_id;
float hash(vec3 p) { p = fract(p * 0.3183099 + 0.1); p *= 17.0;
  return fract(p.x * p.y * p.z * (p.x + p.y + p.z)); }
float vnoise(vec3 x) {
  vec3 i = floor(x); vec3 f = fract(x); f = f * f * (3.0 - 2.0 * f);
  return mix(mix(mix(hash(i), hash(i + vec3(1,0,0)), f.x), mix(hash(i + vec3(0,1,0)), hash(i + vec3(1,1,0)), f.x), f.y),
             mix(mix(hash(i + vec3(0,0,1)), hash(i + vec3(1,0,1)), f.x), mix(hash(i + vec3(0,1,1)), hash(i + vec3(1,1,1)), f.x), f.y), f.z);
}
void main() {
  vec3 n = normalize(world_normal);
  float t = 0.5 * vnoise(world_pos * 2.0) + 0.3 * vnoise(world_pos * 9.0) + 0.2 * vnoise(world_pos * 37.0);
  float pebble = smoothstep(0.78, 0.84, vnoise(world_pos * 23.0 + 7.0));
  vec3 a = albedo * (0.65 + 0.7 * t) * (1.0 - 0.45 * pebble);
  float lambert = max(dot(n, sun_dir), 0.0);
  vec3 c = a * (0.25 * sky / 200.0 + 1.1 * lambert) * 255.0;
  float dist = length(world_pos - eye);
  float fog = 1.0 - exp(-haze * dist / 100.0);
  colour = vec4(mix(c, sky, fog) / 255.0, 1.0);
  depth_id = vec2(view_depth, id);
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

Eigen::Matrix4f to_gl(const Eigen::Isometry3d& X) { return X.matrix().cast<float>(); }

}  // namespace

namespace {
struct GlDraw {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei count = 0;
  Eigen::Vector3f albedo;
};
}  // namespace

struct Renderer::Gl {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> default_buffer;
  GLuint program = 0, fbo = 0, colour_rb = 0, depthid_rb = 0, depth_rb = 0;
  GlDraw terrain, rocks, rover;
  std::vector<unsigned char> rgba;
  std::vector<float> depthid;
};

static GlDraw upload(const Mesh& m, float id, const std::vector<float>* ids,
                     Eigen::Vector3f albedo) {
  GlDraw d;
  d.albedo = albedo;
  std::vector<float> v;
  v.reserve(m.vertices.size() * 7);
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    const Eigen::Vector3f n = i < m.normals.size() ? m.normals[i] : Eigen::Vector3f(0, 0, 1);
    v.insert(v.end(), {m.vertices[i].x(), m.vertices[i].y(), m.vertices[i].z(), n.x(), n.y(), n.z(),
                       ids ? (*ids)[i] : id});
  }
  glGenVertexArrays(1, &d.vao);
  glBindVertexArray(d.vao);
  glGenBuffers(1, &d.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, d.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(float)), v.data(),
               GL_STATIC_DRAW);
  glGenBuffers(1, &d.ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, d.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(m.indices.size() * sizeof(uint32_t)), m.indices.data(),
               GL_STATIC_DRAW);
  for (int a = 0; a < 3; ++a) glEnableVertexAttribArray(a);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), nullptr);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float),
                        reinterpret_cast<void*>(3 * sizeof(float)));
  glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, 7 * sizeof(float),
                        reinterpret_cast<void*>(6 * sizeof(float)));
  d.count = static_cast<GLsizei>(m.indices.size());
  return d;
}

Renderer::Renderer(const CameraParams& p, const World& world, uint64_t seed)
    : p_(p), K_(Intrinsics::from(p)), gl_(std::make_unique<Gl>()), noise_(seed) {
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

  gl_->program = glCreateProgram();
  glAttachShader(gl_->program, compile(GL_VERTEX_SHADER, kVertex));
  glAttachShader(gl_->program, compile(GL_FRAGMENT_SHADER, kFragment));
  glLinkProgram(gl_->program);
  GLint ok = 0;
  glGetProgramiv(gl_->program, GL_LINK_STATUS, &ok);
  if (!ok) throw std::runtime_error("renderer: shader program does not link");

  // off-screen framebuffer: colour, (linear depth, id), depth
  glGenFramebuffers(1, &gl_->fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->fbo);
  auto rb = [&](GLenum format, GLenum attach) {
    GLuint r;
    glGenRenderbuffers(1, &r);
    glBindRenderbuffer(GL_RENDERBUFFER, r);
    glRenderbufferStorage(GL_RENDERBUFFER, format, p.width_px, p.height_px);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, attach, GL_RENDERBUFFER, r);
    return r;
  };
  gl_->colour_rb = rb(GL_RGBA8, GL_COLOR_ATTACHMENT0);
  gl_->depthid_rb = rb(GL_RG32F, GL_COLOR_ATTACHMENT1);
  gl_->depth_rb = rb(GL_DEPTH_COMPONENT24, GL_DEPTH_ATTACHMENT);
  const GLenum bufs[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(2, bufs);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("renderer: the off-screen framebuffer is incomplete");

  // meshes: the terrain, all rocks in one buffer (ids per vertex), the rover
  gl_->terrain = upload(world.terrain().mesh(1), 0.f, nullptr, {0.655f, 0.427f, 0.353f});
  Mesh rocks;
  std::vector<float> ids;
  for (const Rock& r : world.rocks()) {
    append_transformed(rocks, r.mesh, world.rock_pose(r).cast<float>());
    ids.resize(rocks.vertices.size(), static_cast<float>(r.id));
  }
  if (!rocks.indices.empty()) gl_->rocks = upload(rocks, 0.f, &ids, {0.373f, 0.341f, 0.357f});
  gl_->rover =
      upload(world.rover_mesh(), static_cast<float>(kRoverId), nullptr, {0.8f, 0.8f, 0.78f});
  glEnable(GL_DEPTH_TEST);
  glViewport(0, 0, p.width_px, p.height_px);
}

Renderer::~Renderer() {
  if (gl_ && gl_->ctx) OSMesaDestroyContext(gl_->ctx);
}

void Renderer::render(const Eigen::Isometry3d& X_WC, const Eigen::Isometry3d& X_WB,
                      CameraImage& out) {
  const int w = p_.width_px, h = p_.height_px;
  OSMesaMakeCurrent(gl_->ctx, gl_->default_buffer.data(), GL_UNSIGNED_BYTE, w, h);
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->fbo);
  // sky: butterscotch (DOMAIN.md 3); cleared id = sky, depth 0
  const float sky[3] = {200.f, 160.f, 120.f};
  const float clear_colour[4] = {sky[0] / 255.f, sky[1] / 255.f, sky[2] / 255.f, 1.f};
  const float clear_depthid[4] = {0.f, static_cast<float>(kSkyId), 0.f, 0.f};
  glClearBufferfv(GL_COLOR, 0, clear_colour);
  glClearBufferfv(GL_COLOR, 1, clear_depthid);
  glClear(GL_DEPTH_BUFFER_BIT);

  // view: world -> OpenCV camera -> GL camera (y and z flipped); projection from intrinsics
  Eigen::Matrix4f cv2gl = Eigen::Matrix4f::Identity();
  cv2gl(1, 1) = cv2gl(2, 2) = -1;
  const Eigen::Matrix4f view = cv2gl * to_gl(X_WC.inverse());
  const float n = static_cast<float>(p_.near_m), f = static_cast<float>(p_.far_m);
  Eigen::Matrix4f P = Eigen::Matrix4f::Zero();
  P(0, 0) = static_cast<float>(2 * K_.fx / w);
  P(0, 2) = static_cast<float>(1 - 2 * (K_.cx + 0.5) / w);
  P(1, 1) = static_cast<float>(2 * K_.fy / h);
  P(1, 2) = static_cast<float>(2 * (K_.cy + 0.5) / h - 1);
  P(2, 2) = -(f + n) / (f - n);
  P(2, 3) = -2 * f * n / (f - n);
  P(3, 2) = -1;
  glUseProgram(gl_->program);
  auto loc = [&](const char* name) { return glGetUniformLocation(gl_->program, name); };
  glUniformMatrix4fv(loc("view"), 1, GL_FALSE, view.data());
  glUniformMatrix4fv(loc("projection"), 1, GL_FALSE, P.data());
  const double az = p_.sun_azimuth_deg * M_PI / 180, el = p_.sun_elevation_deg * M_PI / 180;
  glUniform3f(loc("sun_dir"), static_cast<float>(std::cos(el) * std::cos(az)),
              static_cast<float>(std::cos(el) * std::sin(az)), static_cast<float>(std::sin(el)));
  glUniform3f(loc("sky"), sky[0], sky[1], sky[2]);
  glUniform1f(loc("haze"), static_cast<float>(p_.haze_optical_depth));
  const Eigen::Vector3f eye = X_WC.translation().cast<float>();
  glUniform3f(loc("eye"), eye.x(), eye.y(), eye.z());
  auto draw = [&](const GlDraw& d, const Eigen::Matrix4f& model) {
    if (!d.count) return;
    glUniformMatrix4fv(loc("model"), 1, GL_FALSE, model.data());
    glUniform3f(loc("albedo"), d.albedo.x(), d.albedo.y(), d.albedo.z());
    glBindVertexArray(d.vao);
    glDrawElements(GL_TRIANGLES, d.count, GL_UNSIGNED_INT, nullptr);
  };
  draw(gl_->terrain, Eigen::Matrix4f::Identity());
  draw(gl_->rocks, Eigen::Matrix4f::Identity());
  draw(gl_->rover, to_gl(X_WB));

  // read back (GL rows are bottom-up)
  gl_->rgba.resize(static_cast<size_t>(w) * h * 4);
  gl_->depthid.resize(static_cast<size_t>(w) * h * 2);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, gl_->rgba.data());
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(0, 0, w, h, GL_RG, GL_FLOAT, gl_->depthid.data());
  out.rgb.create(h, w, CV_8UC3);
  out.depth_m.create(h, w, CV_32F);
  out.instances.create(h, w, CV_16U);
  std::normal_distribution<float> g(0.f, static_cast<float>(p_.read_noise_grey));
  const bool noisy = p_.read_noise_grey > 0;
  for (int r = 0; r < h; ++r) {
    const unsigned char* src = &gl_->rgba[static_cast<size_t>(h - 1 - r) * w * 4];
    const float* di = &gl_->depthid[static_cast<size_t>(h - 1 - r) * w * 2];
    cv::Vec3b* dst = out.rgb.ptr<cv::Vec3b>(r);
    float* dep = out.depth_m.ptr<float>(r);
    uint16_t* ids = out.instances.ptr<uint16_t>(r);
    for (int c = 0; c < w; ++c) {
      for (int k = 0; k < 3; ++k) {
        const float v = src[4 * c + k] + (noisy ? g(noise_) : 0.f);
        dst[c][k] = static_cast<unsigned char>(std::clamp(std::lround(v), 0L, 255L));
      }
      const uint16_t id = static_cast<uint16_t>(std::lround(di[2 * c + 1]));
      ids[c] = id;
      dep[c] = id == kSkyId ? 0.f : di[2 * c];
    }
  }
  cv::Mat grey(h, w, CV_8UC1);
  for (int r = 0; r < h; ++r) {
    const cv::Vec3b* s = out.rgb.ptr<cv::Vec3b>(r);
    unsigned char* d = grey.ptr<unsigned char>(r);
    for (int c = 0; c < w; ++c)  // ITU-R BT.601 luma, as cv::COLOR_RGB2GRAY
      d[c] = static_cast<unsigned char>(
          std::lround(0.299 * s[c][0] + 0.587 * s[c][1] + 0.114 * s[c][2]));
  }
  out.gray = grey;
}

}  // namespace roverloop::sim
