#include "core/random.h"

#include <cmath>

namespace anthesis::core {

namespace {
/// SplitMix64 finaliser, to turn (seed, key) into well-mixed 64-bit values.
uint64_t mix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
}  // namespace

Random::Random(uint64_t seed, uint64_t stream) : state_(0), inc_((stream << 1u) | 1u), seed_(seed) {
  // pcg32_srandom_r
  next_u32();
  state_ += seed;
  next_u32();
}

uint32_t Random::next_u32() {
  const uint64_t old = state_;
  state_ = old * 6364136223846793005ULL + inc_;
  const uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
  const uint32_t rot = static_cast<uint32_t>(old >> 59u);
  return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31u));
}

double Random::uniform() {
  const uint64_t hi = next_u32() >> 5;  // 27 bits
  const uint64_t lo = next_u32() >> 6;  // 26 bits
  return static_cast<double>((hi << 26) | lo) * (1.0 / 9007199254740992.0);
}

uint32_t Random::below(uint32_t n) {
  if (n <= 1) return 0;
  uint64_t m = static_cast<uint64_t>(next_u32()) * n;
  uint32_t l = static_cast<uint32_t>(m);
  if (l < n) {
    const uint32_t t = (0u - n) % n;
    while (l < t) {
      m = static_cast<uint64_t>(next_u32()) * n;
      l = static_cast<uint32_t>(m);
    }
  }
  return static_cast<uint32_t>(m >> 32);
}

int Random::range(int lo, int hi) {
  if (hi <= lo) return lo;
  return lo + static_cast<int>(below(static_cast<uint32_t>(hi - lo + 1)));
}

double Random::normal() {
  double u1 = uniform();
  while (u1 <= 0.0) u1 = uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

Vec3 Random::unit_vector() {
  const double z = uniform(-1.0, 1.0);
  const double a = uniform(0.0, 2.0 * kPi);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(a), r * std::sin(a), z};
}

Random Random::fork(uint64_t key) const { return Random(mix64(seed_ ^ mix64(key)), mix64(key + 0x632be59bd9b4e019ULL)); }

}  // namespace anthesis::core
