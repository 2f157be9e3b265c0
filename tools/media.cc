#include "tools/media.h"

#include <dlfcn.h>

#include <stdexcept>

namespace roverloop::media {

namespace {

const Api& load() {
  // the module is built beside the command; its path is fixed when the build is configured
  const char* path = ROVERLOOP_MEDIA_MODULE;
  void* handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
  if (!handle)
    throw std::runtime_error(std::string("cannot load the media module ") + path + " (" +
                             dlerror() + "); rebuild roverloop (cmake --build build)");
  using Entry = const Api* (*)();
  const auto entry = reinterpret_cast<Entry>(dlsym(handle, "roverloop_media_api"));
  const Api* a = entry ? entry() : nullptr;
  if (!a || a->version != kApiVersion)
    throw std::runtime_error(std::string("the media module ") + path +
                             " is of another build; rebuild roverloop (cmake --build build)");
  return *a;  // the module stays loaded for the life of the process
}

}  // namespace

const Api& api() {
  static const Api& a = load();
  return a;
}

void preload() { api(); }

}  // namespace roverloop::media
