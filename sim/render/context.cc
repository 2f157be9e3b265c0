#include "sim/render/context.h"

// OSMesa and the few GL calls this file makes (glGetString); the passes use sim/render/gl.h
#include <GL/osmesa.h>

#include <stdexcept>

namespace roverloop::sim::render {

struct Context::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> default_buffer;  // RGBA; the passes draw into framebuffers instead
  int width = 0, height = 0;
};

Context::Context(int width, int height) : impl_(std::make_unique<Impl>()) {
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
  impl_->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!impl_->ctx)
    throw std::runtime_error(
        "renderer: OSMesa could not create an OpenGL 3.3 core context (install libosmesa6 from "
        "Mesa 20 or newer: apt-get install libosmesa6)");
  impl_->width = width;
  impl_->height = height;
  impl_->default_buffer.resize(static_cast<size_t>(width) * height * 4);
  if (!OSMesaMakeCurrent(impl_->ctx, impl_->default_buffer.data(), GL_UNSIGNED_BYTE, width, height))
    throw std::runtime_error("renderer: OSMesaMakeCurrent failed");
  info_ = std::string(reinterpret_cast<const char*>(glGetString(GL_VENDOR))) + " / " +
          reinterpret_cast<const char*>(glGetString(GL_RENDERER)) + " / " +
          reinterpret_cast<const char*>(glGetString(GL_VERSION));
}

Context::~Context() {
  if (impl_->ctx) OSMesaDestroyContext(impl_->ctx);
}

void Context::make_current() {
  if (OSMesaGetCurrentContext() != impl_->ctx)
    OSMesaMakeCurrent(impl_->ctx, impl_->default_buffer.data(), GL_UNSIGNED_BYTE, impl_->width,
                      impl_->height);
}

}  // namespace roverloop::sim::render
