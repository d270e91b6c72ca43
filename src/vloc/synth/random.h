#pragma once

// Deterministic pseudo-random numbers for the synthetic world. Every draw is a pure function of
// the seed and the draw order (no std:: distributions, whose output differs between standard
// libraries), so the same seed gives identical worlds, images and files everywhere.

#include <cmath>
#include <cstdint>

namespace vloc::synth {

// SplitMix64 finaliser: a good 64-bit mix of `x`.
inline std::uint64_t Mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Hash of a seed and up to three integers, e.g. lattice coordinates of value noise.
inline std::uint64_t HashInts(std::uint64_t seed, std::int64_t a, std::int64_t b = 0,
                              std::int64_t c = 0) {
  std::uint64_t h = Mix64(seed);
  h = Mix64(h ^ static_cast<std::uint64_t>(a));
  h = Mix64(h ^ (static_cast<std::uint64_t>(b) * 0x632be59bd9b4e019ULL));
  h = Mix64(h ^ (static_cast<std::uint64_t>(c) * 0x85ebca77c2b2ae63ULL));
  return h;
}

// Uniform double in [0, 1) from the top 53 bits of a hash.
inline double HashToUnit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// A sequential generator: the n-th draw is Mix64(seed + n).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(Mix64(seed ^ 0x5eedULL)) {}

  std::uint64_t Next() { return Mix64(state_++); }
  // Uniform in [0, 1).
  double Uniform() { return HashToUnit(Next()); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n > 0.
  int Index(int n) { return static_cast<int>(Uniform() * n); }
  bool Chance(double p) { return Uniform() < p; }
  // Standard normal by Box-Muller (one value per call, deterministic).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // in (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

}  // namespace vloc::synth
