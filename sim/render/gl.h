// OpenGL 3.3 core (through OSMesa, Mesa's llvmpipe) for the renderer's parts: the headers with the
// extension prototypes, and the few helpers they share.
#pragma once

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <Eigen/Geometry>
#include <map>
#include <string>

namespace roverloop::sim::render {

// Compiles and links a program from GLSL bodies, each prefixed with the version and `defines`.
// Throws std::runtime_error with the compiler's log when a shader does not compile.
GLuint link(const char* vs, const char* fs, const std::string& defines = "");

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

// An empty w x h texture, bound, filtered by `filter` and clamped at its edges.
GLuint new_texture(GLenum internal, int w, int h, GLenum format, GLenum type, GLint filter);

// A square colour texture with a framebuffer around it (bound), for the passes drawn once at start.
GLuint texture_target(GLenum format, int size, GLuint& fbo);

inline Eigen::Matrix4f to_gl(const Eigen::Isometry3d& X) { return X.matrix().cast<float>(); }

}  // namespace roverloop::sim::render
