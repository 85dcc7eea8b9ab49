// SplitMix64 (Steele, Lea and Flood 2014): the project's portable, seedable generator. The same
// seed gives the same stream on every platform and compiler (std::uniform_*_distribution do not),
// so bakes, evaluations and synthesized corpora are reproducible bit for bit.
#pragma once

#include <cstdint>

namespace anima {

struct SplitMix64 {
  uint64_t state = 0;

  uint64_t next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
};

}  // namespace anima
