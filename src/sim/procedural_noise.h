#pragma once

// The built-in worlds' randomness and noise, the same on every platform and standard library.
// Internal to the built-in worlds (sim/builtin_worlds.cc); not an API.

#include <cmath>
#include <cstdint>

namespace burrow::sim::procedural {

// Deterministic randomness: splitmix64 and hashed lattice noise (std:: distributions differ
// between standard libraries; these do not).

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(map::mix64(seed ^ 0x5eed0f0a11ce5ULL)) {}
  std::uint64_t next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    return map::mix64(state_);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  std::size_t index(std::size_t n) {
    return static_cast<std::size_t>(uniform() * static_cast<double>(n)) % n;
  }
  bool chance(double p) { return uniform() < p; }

 private:
  std::uint64_t state_;
};

inline double lattice(std::uint64_t seed, std::int64_t i, std::int64_t j) {
  const std::uint64_t h =
      map::mix64(seed ^ map::mix64(static_cast<std::uint64_t>(i) * 0x9e3779b97f4a7c15ULL ^
                                   static_cast<std::uint64_t>(j) * 0xc2b2ae3d27d4eb4fULL));
  return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;  // [-1, 1)
}

// Value noise on the unit lattice with a quintic fade: smooth, in [-1, 1].
inline double value_noise(double x, double y, std::uint64_t seed) {
  const double fx = std::floor(x);
  const double fy = std::floor(y);
  const auto i = static_cast<std::int64_t>(fx);
  const auto j = static_cast<std::int64_t>(fy);
  auto fade = [](double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); };
  const double u = fade(x - fx);
  const double v = fade(y - fy);
  const double a = lattice(seed, i, j);
  const double b = lattice(seed, i + 1, j);
  const double c = lattice(seed, i, j + 1);
  const double d = lattice(seed, i + 1, j + 1);
  return (a + (b - a) * u) + ((c + (d - c) * u) - (a + (b - a) * u)) * v;
}

// A few octaves of value noise, features about `wavelength` metres across, in about [-1, 1].
inline double fbm(double x, double y, double wavelength, int octaves, std::uint64_t seed) {
  double sum = 0.0;
  double amp = 1.0;
  double norm = 0.0;
  double f = 1.0 / wavelength;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * value_noise(x * f, y * f, seed + 977 * static_cast<std::uint64_t>(o));
    norm += amp;
    amp *= 0.5;
    f *= 2.03;
  }
  return sum / norm;
}

}  // namespace burrow::sim::procedural
