#include "common/rng.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pomona {
namespace {

std::uint64_t SplitMix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

}  // namespace

std::uint64_t HashName(std::string_view name) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : name) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

Rng::Rng(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (auto& s : s_) s = SplitMix64(x);
}

Rng::Rng(std::uint64_t seed, std::string_view stream) : Rng(seed ^ Rotl(HashName(stream), 17)) {}

std::uint64_t Rng::NextU64() {
  const std::uint64_t result = Rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = Rotl(s_[3], 45);
  return result;
}

double Rng::Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

double Rng::Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

int Rng::UniformInt(int lo, int hi) {
  if (hi < lo) {
    throw std::invalid_argument("Rng::UniformInt: empty range [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
  }
  const std::uint64_t span = static_cast<std::uint64_t>(static_cast<std::int64_t>(hi) - lo) + 1;
  // Rejection sampling keeps the draw unbiased.
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % span;
  std::uint64_t r;
  do {
    r = NextU64();
  } while (r >= limit);
  return static_cast<int>(lo + static_cast<std::int64_t>(r % span));
}

double Rng::Normal(double mu, double sigma) {
  double u1 = Uniform();
  while (u1 <= 0.0) u1 = Uniform();
  const double u2 = Uniform();
  return mu + sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

namespace {

// The ziggurat of exp(-x^2 / 2) in kLayers strips of equal area kArea: x[0] = kArea / f(kTail) is
// the base strip's width (its part beyond kTail is the tail), x[1] = kTail, x[i + 1] from
// x[i] (f(x[i + 1]) - f(x[i])) = kArea, x[kLayers] = 0; f_[i] = f(x[i]).
constexpr int kLayers = 128;
constexpr double kTail = 3.442619855899;
constexpr double kArea = 9.91256303526217e-3;

struct Ziggurat {
  double x[kLayers + 1], f[kLayers + 1];
  Ziggurat() {
    auto pdf = [](double v) { return std::exp(-0.5 * v * v); };
    x[0] = kArea / pdf(kTail);
    x[1] = kTail;
    for (int i = 1; i < kLayers - 1; ++i) x[i + 1] = std::sqrt(-2.0 * std::log(kArea / x[i] + pdf(x[i])));
    x[kLayers] = 0.0;
    for (int i = 0; i <= kLayers; ++i) f[i] = pdf(x[i]);
  }
};

const Ziggurat& Layers() {
  static const Ziggurat z;
  return z;
}

}  // namespace

double Rng::NormalZiggurat(double mu, double sigma) {
  const Ziggurat& z = Layers();
  for (;;) {
    const std::uint64_t bits = NextU64();
    const int i = static_cast<int>(bits & (kLayers - 1));
    // Signed uniform in (-1, 1) from the top 53 bits.
    const double u = 2.0 * (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53 - 1.0;
    const double v = u * z.x[i];
    if (std::abs(v) < z.x[i + 1]) return mu + sigma * v;  // inside the strip's core
    if (i == 0) {
      // The tail beyond kTail (Marsaglia's method for it).
      double t, y;
      do {
        double u1 = Uniform(), u2 = Uniform();
        while (u1 <= 0.0) u1 = Uniform();
        while (u2 <= 0.0) u2 = Uniform();
        t = -std::log(u1) / kTail;
        y = -std::log(u2);
      } while (2.0 * y < t * t);
      return mu + sigma * (u < 0.0 ? -(kTail + t) : kTail + t);
    }
    // The strip's part beyond the next one's width: under the curve, or try again.
    if (z.f[i] + Uniform() * (z.f[i + 1] - z.f[i]) < std::exp(-0.5 * v * v)) return mu + sigma * v;
  }
}

Rng Rng::Fork(std::string_view name) { return Rng(NextU64() ^ HashName(name)); }

}  // namespace pomona
