// One seed per scenario; every component derives its own generator from it by name, so adding a
// draw in one component never shifts another's. No global generator anywhere.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>

namespace roverloop::sim {

// FNV-1a, 64 bit: stream names here, file and scenario identities in the tools
inline uint64_t fnv1a(std::string_view text) {
  uint64_t h = 1469598103934665603ull;
  for (char c : text) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}

// splitmix64's output function (Steele, Lea and Flood 2014): a bijective mix of 64 bits
inline uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// splitmix64 at state x: a hash of x, e.g. a pixel's noise draws from (frame key + pixel)
inline uint64_t splitmix64(uint64_t x) { return mix64(x + 0x9e3779b97f4a7c15ull); }

// splitmix64 of the seed mixed with an FNV-1a hash of the stream name
inline uint64_t derive_seed(uint64_t seed, std::string_view stream) {
  const uint64_t h = fnv1a(stream);
  return mix64(seed + 0x9e3779b97f4a7c15ull * (h | 1));
}

inline std::mt19937_64 make_rng(uint64_t seed, std::string_view stream) {
  return std::mt19937_64(derive_seed(seed, stream));
}

// uniform in [0, 1) from the generator's bits (the same on every standard library)
inline double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

}  // namespace roverloop::sim
