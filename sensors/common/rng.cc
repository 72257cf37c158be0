#include "sensors/common/rng.h"

#include <array>
#include <cmath>
#include <cstdio>

namespace gvo {

uint64_t Fnv1a64(const std::string& bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string Fnv1a64Hex(const std::string& bytes) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(Fnv1a64(bytes)));
  return buf;
}

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

uint64_t DeriveSeed(uint64_t base_seed, const std::string& stream_name) {
  return SplitMix64(base_seed ^ Fnv1a64(stream_name));
}

uint64_t DeriveSeed(uint64_t stream_seed, uint64_t sub_index) {
  return SplitMix64(stream_seed + SplitMix64(sub_index + 0x632be59bd9b4e019ULL));
}

Rng::Rng(uint64_t seed) {
  uint64_t x = seed;
  for (auto& s : s_) {
    x = SplitMix64(x);
    s = x;
  }
}

static inline uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

uint64_t Rng::NextU64() {
  // xoshiro256** (Blackman and Vigna, 2018).
  const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
  const uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = Rotl(s_[3], 45);
  return result;
}

double Rng::Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

double Rng::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u, v, s;
  do {
    u = 2.0 * Uniform() - 1.0;
    v = 2.0 * Uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

int64_t Rng::UniformInt(int64_t lo, int64_t hi) {
  const uint64_t span = static_cast<uint64_t>(hi - lo) + 1;
  if (span == 0) return static_cast<int64_t>(NextU64());
  return lo + static_cast<int64_t>(NextU64() % span);
}

namespace {

// The ziggurat's layers for f(x) = exp(-x^2 / 2): layer i covers [0, x[i]] x [f(x[i]), f(x[i+1])],
// every one of area kArea; layer 0 is the base strip [0, x[0]] x [0, f(R)] with the tail
// beyond R folded in (x[0] = kArea / f(R)); x[1] = R and x[128] = 0. The constants are
// Marsaglia and Tsang's for 128 layers.
constexpr int kLayers = 128;
constexpr double kR = 3.442619855899;
constexpr double kArea = 9.91256303526217e-3;

double Gauss(double x) { return std::exp(-0.5 * x * x); }

struct ZigguratTables {
  std::array<double, kLayers + 1> x{};
  std::array<double, kLayers + 1> f{};
  ZigguratTables() {
    x[0] = kArea / Gauss(kR);
    x[1] = kR;
    for (int i = 2; i < kLayers; ++i) x[i] = std::sqrt(-2.0 * std::log(Gauss(x[i - 1]) + kArea / x[i - 1]));
    x[kLayers] = 0.0;
    for (int i = 0; i <= kLayers; ++i) f[i] = Gauss(x[i]);
  }
};

const ZigguratTables& Tables() {
  static const ZigguratTables t;
  return t;
}

}  // namespace

const std::array<double, kLayers + 1>& ZigguratEdges() { return Tables().x; }

double Rng::ZigguratNormal() {
  const ZigguratTables& t = Tables();
  for (;;) {
    const uint64_t bits = NextU64();
    const int i = static_cast<int>(bits & (kLayers - 1));
    const double u = static_cast<double>(bits >> 11) * 0x1.0p-52 - 1.0;  // [-1, 1)
    const double x = u * t.x[i];
    if (std::fabs(x) < t.x[i + 1]) return x;  // inside the layer, under the curve
    if (i == 0) {
      // the tail beyond R (Marsaglia 1964): a = -ln(U1) / R, accepted when -2 ln(U2) > a^2
      double a, b;
      do {
        a = -std::log(1.0 - Uniform()) / kR;
        b = -std::log(1.0 - Uniform());
      } while (2.0 * b < a * a);
      return u < 0.0 ? -(kR + a) : kR + a;
    }
    // the wedge between the layer's rectangle and the curve
    const double y = t.f[i] + Uniform() * (t.f[i + 1] - t.f[i]);
    if (y < Gauss(x)) return x;
  }
}

}  // namespace gvo
