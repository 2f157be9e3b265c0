#include "sim/render/bake_cache.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <system_error>

#include "sim/random.h"
#include "sim/render/shader_sources.h"

namespace roverloop::sim::render {
namespace fs = std::filesystem;

namespace {

// A 64-bit hash over byte runs, eight bytes at a time, each folded into the state by splitmix64:
// a cache key, not a cryptographic one.
class Hash {
 public:
  void bytes(const void* data, size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      uint64_t w;
      std::memcpy(&w, b + i, 8);
      h_ = splitmix64(h_ ^ w);
    }
    uint64_t tail = 0;
    if (n > i) std::memcpy(&tail, b + i, n - i);
    h_ = splitmix64(h_ ^ tail ^ (static_cast<uint64_t>(n) << 56));
  }
  template <class T>
  void value(const T& v) {
    bytes(&v, sizeof v);
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    value(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }
  void text(const std::string& s) {
    value(s.size());
    bytes(s.data(), s.size());
  }
  uint64_t digest() const { return h_; }

 private:
  uint64_t h_ = 0;
};

constexpr char kMagic[] = "roverloop baked light 1\n";  // the file format's version
constexpr char kEnd[] = "end\n";

fs::path entry(const fs::path& dir, uint64_t key) {
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.light", static_cast<unsigned long long>(key));
  return dir / name;
}

template <class T>
void put(std::ofstream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
bool get(std::ifstream& in, T& v) {
  return static_cast<bool>(in.read(reinterpret_cast<char*>(&v), sizeof v));
}

}  // namespace

uint64_t bake_key(const CameraParams& p, const Terrain& terrain, const SceneGeometry& scene,
                  const std::string& gl_info) {
  Hash h;
  h.text(kMagic);
  for (const char* s : {shaders::shadow_vertex, shaders::shadow_fragment, shaders::bake_vertex,
                        shaders::bake_fragment})
    h.text(s);
  h.text(gl_info);
  h.value(p.sun_azimuth_deg);
  h.value(p.sun_elevation_deg);
  h.value(p.shadow_map_px);
  h.value(p.light_map_px);
  h.value(terrain.half_size());
  h.vec(scene.terrain.vertices);  // the heights at full detail, and their normals
  h.vec(scene.rocks.vertices);
  h.value(scene.terrain.count);
  h.value(scene.rocks.count);
  for (const Tile& t : scene.tiles) {
    h.value(t.box.lo);
    h.value(t.box.hi);
    for (const Range* r : {&t.levels.front(), &t.rocks}) {
      h.value(r->first);
      h.value(r->count);
    }
  }
  return h.digest();
}

std::optional<BakedLight> load_baked_light(const fs::path& dir, uint64_t key) {
  std::ifstream in(entry(dir, key), std::ios::binary);
  if (!in) return std::nullopt;
  char magic[sizeof kMagic - 1];
  uint64_t stored = 0;
  uint32_t levels = 0;
  if (!in.read(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof magic) != 0 ||
      !get(in, stored) || stored != key || !get(in, levels) || levels == 0 || levels > 32)
    return std::nullopt;
  BakedLight b;
  b.levels.resize(levels);
  for (BakedLight::Level& l : b.levels) {
    if (!get(in, l.width) || !get(in, l.height) || l.width <= 0 || l.height <= 0 ||
        l.width > 8192 || l.height > 8192)
      return std::nullopt;
    l.texels.resize(static_cast<size_t>(l.width) * l.height);
    if (!in.read(reinterpret_cast<char*>(l.texels.data()),
                 static_cast<std::streamsize>(l.texels.size())))
      return std::nullopt;
  }
  uint64_t rocks = 0;
  if (!in.read(reinterpret_cast<char*>(b.xy.data()), 4 * sizeof(float)) || !get(in, rocks) ||
      rocks > (uint64_t{1} << 28))
    return std::nullopt;
  b.rock_shadow.resize(rocks);
  char end[sizeof kEnd - 1];
  if (!in.read(reinterpret_cast<char*>(b.rock_shadow.data()),
               static_cast<std::streamsize>(rocks * sizeof(float))) ||
      !in.read(end, sizeof end) || std::memcmp(end, kEnd, sizeof end) != 0 ||
      in.peek() != std::ifstream::traits_type::eof())
    return std::nullopt;
  return b;
}

void save_baked_light(const fs::path& dir, uint64_t key, const BakedLight& light, size_t keep) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path final_path = entry(dir, key);
  fs::path tmp = final_path;
  tmp += ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return;
    out.write(kMagic, sizeof kMagic - 1);
    put(out, key);
    put(out, static_cast<uint32_t>(light.levels.size()));
    for (const BakedLight::Level& l : light.levels) {
      put(out, l.width);
      put(out, l.height);
      out.write(reinterpret_cast<const char*>(l.texels.data()),
                static_cast<std::streamsize>(l.texels.size()));
    }
    out.write(reinterpret_cast<const char*>(light.xy.data()), 4 * sizeof(float));
    put(out, static_cast<uint64_t>(light.rock_shadow.size()));
    out.write(reinterpret_cast<const char*>(light.rock_shadow.data()),
              static_cast<std::streamsize>(light.rock_shadow.size() * sizeof(float)));
    out.write(kEnd, sizeof kEnd - 1);
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      return;
    }
  }
  fs::rename(tmp, final_path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return;
  }
  // the newest `keep` entries stay (another renderer may be removing the same ones: no errors)
  std::vector<std::pair<fs::file_time_type, fs::path>> entries;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".light") entries.emplace_back(e.last_write_time(ec), e.path());
  if (entries.size() <= keep) return;
  std::sort(entries.begin(), entries.end(), std::greater<>());
  for (size_t i = keep; i < entries.size(); ++i)
    if (entries[i].second != final_path) fs::remove(entries[i].second, ec);
}

}  // namespace roverloop::sim::render
