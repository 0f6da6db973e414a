#include "mvf/util/random.h"

namespace mvf {

std::uint64_t Rng::DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  // SplitMix64 finaliser over the pair: well-mixed, cheap, and stable across platforms.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace mvf
