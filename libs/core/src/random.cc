#include "vmpc/core/random.h"

#include <cmath>

#include "vmpc/core/error.h"

namespace vmpc {
namespace {

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

std::uint64_t DeriveSeed(std::uint64_t seed, std::initializer_list<std::uint64_t> stream) {
  std::uint64_t h = SplitMix64(seed);
  for (std::uint64_t s : stream) h = SplitMix64(h ^ SplitMix64(s + 0x632be59bd9b4e019ULL));
  return h;
}

// The distributions are written out rather than taken from <random>, whose
// algorithms differ between standard libraries: a seed must give the same
// numbers everywhere.
double Rng::Uniform(double lo, double hi) {
  const double u = static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0);
  return lo + (hi - lo) * u;
}

double Rng::Normal(double mean, double stddev) {
  VMPC_CHECK(stddev >= 0, "Rng::Normal: stddev must be >= 0, got ", stddev);
  // Box-Muller; one draw per call keeps the stream position simple.
  double u1 = Uniform();
  while (u1 <= 0.0) u1 = Uniform();
  const double u2 = Uniform();
  return mean + stddev * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

std::int64_t Rng::Int(std::int64_t lo, std::int64_t hi) {
  VMPC_CHECK(lo <= hi, "Rng::Int: empty range [", lo, ", ", hi, "]");
  const std::uint64_t span = static_cast<std::uint64_t>(hi - lo) + 1;
  if (span == 0) return static_cast<std::int64_t>(engine_());
  // Rejection sampling avoids modulo bias.
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % span;
  std::uint64_t r;
  do {
    r = engine_();
  } while (r >= limit);
  return lo + static_cast<std::int64_t>(r % span);
}

bool Rng::Bernoulli(double p) { return Uniform() < p; }

}  // namespace vmpc
