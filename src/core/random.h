#pragma once
/// The one random generator of Anthesis: PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast
/// Space-Efficient Statistically Good Algorithms for Random Number Generation", the
/// XSH-RR 64/32 variant). Every draw is defined here, not by std:: distributions, so the same
/// seed gives the same numbers with every compiler and standard library.
#include <cstdint>

#include "core/types.h"

namespace anthesis::core {

class Random {
 public:
  explicit Random(uint64_t seed = 0x853c49e6748fea9bULL, uint64_t stream = 0xda3e39cb94b95bdbULL);

  uint32_t next_u32();
  /// Uniform in [0, 1) with 53 random bits.
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), unbiased (Lemire's method with rejection); n >= 1.
  uint32_t below(uint32_t n);
  /// Uniform integer in [lo, hi], inclusive.
  int range(int lo, int hi);
  /// Standard normal by the Box-Muller transform (one value a call).
  double normal();
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  /// Symmetric jitter: uniform in [-amount, amount].
  double jitter(double amount) { return uniform(-amount, amount); }
  /// A uniformly distributed unit vector.
  Vec3 unit_vector();
  /// An independent generator derived from this one's seed and `key` (e.g. an organ index), so
  /// that adding draws in one part does not shift the numbers of another.
  Random fork(uint64_t key) const;

 private:
  uint64_t state_;
  uint64_t inc_;
  uint64_t seed_;
};

}  // namespace anthesis::core
