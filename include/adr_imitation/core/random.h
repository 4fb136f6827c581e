// Deterministic random numbers for training: the same seed gives the same stream on every
// platform and standard library (std::normal_distribution is implementation-defined).
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

namespace adr_imitation::core {

/// xoshiro256** generator seeded through splitmix64, with uniform and standard-normal draws.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) { reseed(seed); }

  /// Restarts the stream from `seed`.
  void reseed(std::uint64_t seed) {
    for (auto& word : state_) {
      seed += 0x9E3779B97F4A7C15ULL;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      word = z ^ (z >> 31);
    }
    has_spare_normal_ = false;
  }

  /// Next raw 64-bit value.
  std::uint64_t next() {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }

  /// Uniform double in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  /// Uniform double in [low, high).
  double uniform(double low, double high) { return low + (high - low) * uniform(); }

  /// Uniform integer in [0, n); n must be > 0.
  std::uint64_t index(std::uint64_t n) { return next() % n; }

  /// Standard normal draw (Box-Muller, the spare value is kept for the next call).
  double normal() {
    if (has_spare_normal_) {
      has_spare_normal_ = false;
      return spare_normal_;
    }
    double u1 = uniform();
    while (u1 <= 0.0)
      u1 = uniform();
    const double u2 = uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 6.283185307179586476925 * u2;
    spare_normal_ = radius * std::sin(angle);
    has_spare_normal_ = true;
    return radius * std::cos(angle);
  }

  /// Fills `matrix` with independent standard normal draws (column by column).
  template <typename Derived>
  void fill_normal(Eigen::DenseBase<Derived>& matrix) {
    for (Eigen::Index col = 0; col < matrix.cols(); ++col) {
      for (Eigen::Index row = 0; row < matrix.rows(); ++row) {
        matrix(row, col) = static_cast<typename Derived::Scalar>(normal());
      }
    }
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  std::uint64_t state_[4];
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

}  // namespace adr_imitation::core
