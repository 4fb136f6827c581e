// Minibatch samplers of the trainer: index batches drawn with replacement from a pool of
// sample indices, uniformly or in proportion to per-sample weights. Deterministic per seed;
// next() reuses one preallocated index vector.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "adr_imitation/core/random.h"

namespace adr_imitation::core {

/// Uniform batches (with replacement) of the indices listed in `pool`.
class BatchSampler {
 public:
  /// `pool` must outlive the sampler and be non-empty.
  BatchSampler(const std::vector<std::int64_t>& pool, int batch_size, std::uint64_t seed)
      : pool_(pool), indices_(batch_size), rng_(seed) {}

  /// The next batch of `batch_size` indices (valid until the next call).
  const std::vector<std::int64_t>& next() {
    for (auto& index : indices_)
      index = pool_[rng_.index(pool_.size())];
    return indices_;
  }

 private:
  const std::vector<std::int64_t>& pool_;
  std::vector<std::int64_t> indices_;
  Rng rng_;
};

/// Batches (with replacement) of the indices of `pool`, index i drawn with probability
/// weights(i) / sum over the pool; indices of weight 0 are never drawn. Inverse CDF by binary
/// search over the cumulative weights (O(log n) per draw).
class WeightedBatchSampler {
 public:
  /// `pool` must outlive the sampler; `weights` is indexed by sample (not by pool position), is
  /// non-negative and has a positive sum over the pool.
  WeightedBatchSampler(const std::vector<std::int64_t>& pool, const Eigen::VectorXf& weights,
                       int batch_size, std::uint64_t seed)
      : pool_(pool), cumulative_(pool.size()), indices_(batch_size), rng_(seed) {
    double total = 0.0;
    for (std::size_t k = 0; k < pool.size(); ++k) {
      total += static_cast<double>(weights(pool[k]));
      cumulative_[k] = total;
    }
    total_ = total;
  }

  /// The next batch of `batch_size` indices (valid until the next call).
  const std::vector<std::int64_t>& next() {
    for (auto& index : indices_) {
      // the first position whose cumulative weight exceeds u * total: never a weight-0 entry
      const double target = rng_.uniform() * total_;
      const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), target);
      const std::size_t k = std::min<std::size_t>(it - cumulative_.begin(), pool_.size() - 1);
      index = pool_[k];
    }
    return indices_;
  }

 private:
  const std::vector<std::int64_t>& pool_;
  std::vector<double> cumulative_;
  double total_ = 0.0;
  std::vector<std::int64_t> indices_;
  Rng rng_;
};

}  // namespace adr_imitation::core
