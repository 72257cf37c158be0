// Deterministic random streams.
//
// Every noise source owns one Rng, seeded from the scenario seed and the
// stream's name (and, for per-satellite streams, the satellite), so that
// changing one stream's seed leaves every other stream's samples unchanged.
// The generator (xoshiro256**) and the normal samplers (Marsaglia polar, and
// the ziggurat for bulk draws) are implemented here, not taken from <random>,
// whose distributions differ between standard libraries: the same seed gives
// the same bytes wherever the C library's exp and log round alike (the
// ziggurat's wedge and tail tests call them; the polar test does not).
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace gvo {

// 64-bit FNV-1a of a byte string: used for stream names and scenario hashes.
uint64_t Fnv1a64(const std::string& bytes);
// The same as 16 lower-case hex digits (job, build and score hashes in result files).
std::string Fnv1a64Hex(const std::string& bytes);

// SplitMix64 finaliser: mixes a 64-bit value into a well-distributed one.
uint64_t SplitMix64(uint64_t x);

// Seed of a named stream derived from a base seed.
uint64_t DeriveSeed(uint64_t base_seed, const std::string& stream_name);
// Seed of a sub-stream (e.g. one satellite) of a stream.
uint64_t DeriveSeed(uint64_t stream_seed, uint64_t sub_index);

class Rng {
 public:
  explicit Rng(uint64_t seed = 0);
  uint64_t NextU64();
  // Uniform in [0, 1).
  double Uniform();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal.
  double Normal();
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }
  // Standard normal by the ziggurat method (Marsaglia and Tsang, J. Stat. Softw. 5(8), 2000;
  // 128 layers, the layer index and the abscissa from disjoint bits of one 64-bit draw), about
  // twice as fast as Normal(): for bulk draws such as every pixel's sensor noise. Its
  // sequence is not Normal()'s.
  double ZigguratNormal();
  // Uniform integer in [lo, hi] (inclusive).
  int64_t UniformInt(int64_t lo, int64_t hi);

 private:
  uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// The ziggurat's layer edges x[0..128] for f(x) = exp(-x^2 / 2) (exposed for tests): layer i
// in 1..127 is [0, x[i]] x [f(x[i]), f(x[i+1])], layer 0 the strip [0, R] x [0, f(R)] with the
// tail beyond R = x[1], x[0] = V / f(R), x[128] = 0; every layer has the area V.
const std::array<double, 129>& ZigguratEdges();

}  // namespace gvo
