#pragma once
/// Seeded random numbers.  Every random thing in vmpc takes a seed from config;
/// independent streams are derived from (seed, stream ids) so that, e.g.,
/// trajectory i of a collection depends only on (seed, i) and not on the
/// number of workers.  No global generator, no std::random_device.
///
///   vmpc::Rng rng(vmpc::DeriveSeed(cfg.seed, {trajectory_index}));
///   double x = rng.Normal(0.0, 0.035);
#include <cstdint>
#include <initializer_list>
#include <random>

namespace vmpc {

/// SplitMix64 mixing of a seed with stream ids; equal inputs give equal seeds,
/// and nearby inputs give unrelated ones.
std::uint64_t DeriveSeed(std::uint64_t seed, std::initializer_list<std::uint64_t> stream);

/// A small seeded generator with the distributions vmpc uses.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [lo, hi).
  double Uniform(double lo = 0.0, double hi = 1.0);
  /// Normal with the given mean and standard deviation (>= 0).
  double Normal(double mean = 0.0, double stddev = 1.0);
  /// Uniform integer in [lo, hi] (inclusive).
  std::int64_t Int(std::int64_t lo, std::int64_t hi);
  /// True with probability p.
  bool Bernoulli(double p);

  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace vmpc
