#pragma once
// Seeded random numbers. Every random draw in visnav goes through an explicitly passed Rng, so the
// same scenario and seed give the same run on every machine (std distributions are not portable,
// so the normal draw is our own Box-Muller on top of the portable mt19937_64 engine).
#include <cstdint>
#include <random>

namespace visnav::core {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1) : engine_(seed) {}

  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n).
  std::uint64_t index(std::uint64_t n) { return n == 0 ? 0 : engine_() % n; }
  double normal(double mean = 0.0, double stddev = 1.0);
  std::uint64_t next() { return engine_(); }
  /// A child generator for an independent stream (e.g. one per noise source).
  Rng split() { return Rng(engine_() ^ 0x9E3779B97F4A7C15ull); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace visnav::core

// Every module uses these: visible as visnav::Rng too (docs/architecture.md, Names).
namespace visnav {
using core::Rng;
}  // namespace visnav
