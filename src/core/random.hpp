#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>

namespace slamlab {

// Seeded random numbers that are the same bit for bit under every standard library:
// std::mt19937_64's raw output is fixed by the standard, its distributions are not
// (see shared/notes/random.md), so the conversions to numbers are ours.
class RandomStream {
 public:
  // Independent streams of one run: the seed and a stream number are mixed (SplitMix64),
  // so adding draws to one stream never shifts another.
  RandomStream(std::uint64_t seed, std::uint64_t stream);

  std::uint64_t next_u64() { return engine_(); }
  // Uniform in [0, 1), from the top 53 bits.
  double uniform();
  // Standard normal, Marsaglia polar method (pairs; the spare is kept).
  double normal();
  // A zero-mean Gaussian vector with covariance L L^T, given L.
  template <int N>
  Eigen::Matrix<double, N, 1> gaussian(const Eigen::Matrix<double, N, N>& sqrt_cov) {
    Eigen::Matrix<double, N, 1> e;
    for (int i = 0; i < N; ++i) e(i) = normal();
    return sqrt_cov * e;
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

std::uint64_t splitmix64(std::uint64_t x);

}  // namespace slamlab
