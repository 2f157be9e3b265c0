// The renderer's OpenGL context: OSMesa (Mesa's llvmpipe) drawing off-screen, so that the camera
// needs no display and no GPU.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace roverloop::sim::render {

class Context {
 public:
  // Creates a 3.3 core context with a w x h default buffer and makes it current. Throws
  // std::runtime_error with a clear message when OSMesa or a 3.3 core context is not available.
  Context(int width, int height);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // Makes the context current again when another one drew last.
  void make_current();
  const std::string& info() const { return info_; }  // vendor / renderer / version

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string info_;
};

}  // namespace roverloop::sim::render
