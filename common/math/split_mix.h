#pragma once
// SplitMix64 (Steele, Lea, Flood, OOPSLA 2014): decorrelates seeds and keys into one 64-bit value;
// the same on every platform.
#include <cstdint>

namespace herding::core {

inline std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace herding::core
