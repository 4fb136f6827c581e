// Helpers of the benchmarks: a monotonic clock in seconds, percentiles and training a model of
// given network sizes on the synthetic problem (a few steps: latency does not depend on the
// weights).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/core/trainer.h"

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

/// ADR (with density models) of the given sizes on the synthetic problem, `steps` VAE and
/// policy steps; exits with a message when training fails.
inline core::Model train_sized_model(int state_dim, int action_dim,
                                     const std::vector<int>& vae_hidden,
                                     const std::vector<int>& policy_hidden, int steps) {
  core::SyntheticProblemConfig problem_config;
  problem_config.state_dim = state_dim;
  problem_config.action_dim = action_dim;
  problem_config.suboptimal_episodes = 20;
  const core::SyntheticProblem problem = core::make_synthetic_problem(problem_config);
  core::TrainerConfig config = core::TrainerConfig::quick();
  config.vae_hidden = vae_hidden;
  config.policy_hidden = policy_hidden;
  config.vae_steps = steps;
  config.policy_steps = steps;
  const core::TrainingResult result = core::train(problem.dataset, config);
  if (!result.ok()) {
    std::printf("training failed: %s\n", result.message.c_str());
    std::exit(1);
  }
  return result.model;
}

}  // namespace adr_imitation::bench
