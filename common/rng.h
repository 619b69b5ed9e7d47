#pragma once

#include <cstdint>
#include <string_view>

namespace pomona {

// Seeded pseudo-random stream (xoshiro256** seeded through splitmix64). Distributions are computed
// here from raw bits, so a given seed yields the same numbers with any standard library.
// Each subsystem derives its own stream with Rng(seed, "orchard"), so adding draws in one
// subsystem never shifts another's numbers.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  // A stream for subsystem `stream` of a scenario seeded with `seed`.
  Rng(std::uint64_t seed, std::string_view stream);

  std::uint64_t NextU64();
  // Uniform in [0, 1).
  double Uniform();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi);
  // Uniform integer in [lo, hi] (inclusive); throws std::invalid_argument if hi < lo.
  int UniformInt(int lo, int hi);
  // Normal with mean mu and standard deviation sigma (Box-Muller, no cached second value).
  double Normal(double mu = 0.0, double sigma = 1.0);
  // The same distribution by the ziggurat method (128 layers; one 64-bit draw for about 99 % of
  // samples, no transcendental functions on that path): several times faster than Normal, for
  // per-pixel noise. Its own sequence, not Normal's.
  double NormalZiggurat(double mu = 0.0, double sigma = 1.0);
  bool Bernoulli(double p) { return Uniform() < p; }
  // A child stream: deterministic in this stream's state, independent in practice.
  Rng Fork(std::string_view name);

 private:
  std::uint64_t s_[4];
};

// 64-bit FNV-1a hash of a string, used to name streams.
std::uint64_t HashName(std::string_view name);

}  // namespace pomona
