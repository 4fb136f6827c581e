// Helpers of the benchmarks: a monotonic clock in seconds, percentiles and a model of given
// network sizes (a few training steps: latency does not depend on the weights).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "adr_imitation/core/synthetic.h"

namespace adr_imitation::bench {

inline double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// The q-quantile (0..1) of `values` (0 when empty).
inline double percentile(std::vector<double> values, double q) {
  if (values.empty())
    return 0.0;
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(values.size() - 1) + 0.5);
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[static_cast<std::size_t>(k)];
}

/// core::train_sized_synthetic_model(), or exit with a message when training fails.
inline core::Model train_sized_model(int state_dim, int action_dim,
                                     const std::vector<int>& vae_hidden,
                                     const std::vector<int>& policy_hidden, int steps) {
  core::TrainingResult result =
      core::train_sized_synthetic_model(state_dim, action_dim, vae_hidden, policy_hidden, steps);
  if (!result.ok()) {
    std::printf("training failed: %s\n", result.message.c_str());
    std::exit(1);
  }
  return std::move(result.model);
}

}  // namespace adr_imitation::bench
