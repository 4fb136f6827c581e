// Tiny models trained in-process for the serve tests (a few hundred steps, well under a second).
#pragma once

#include <string>

#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/core/trainer.h"

namespace adr_imitation::serve_test {

/// ADR (with density models and the OOD calibration quantiles) on the synthetic problem, or
/// BC on all data (no density models) when `density` is false.
inline core::Model train_tiny_model(int state_dim = 4, int action_dim = 2, std::uint64_t seed = 1,
                                    bool density = true) {
  core::SyntheticProblemConfig problem_config;
  problem_config.state_dim = state_dim;
  problem_config.action_dim = action_dim;
  problem_config.suboptimal_episodes = 20;
  problem_config.demonstration_episodes = 4;
  problem_config.test_states = 10;
  problem_config.seed = seed;
  const core::SyntheticProblem problem = core::make_synthetic_problem(problem_config);
  core::TrainerConfig config = core::TrainerConfig::quick();
  config.algorithm = density ? core::Algorithm::kAdr : core::Algorithm::kBcAll;
  config.seed = seed;
  config.vae_hidden = {32, 32};
  config.vae_steps = 150;
  config.policy_hidden = {32, 32};
  config.policy_steps = 200;
  config.vae_batch_size = 64;
  config.policy_batch_size = 64;
  const core::TrainingResult result = core::train(problem.dataset, config);
  if (!result.ok())
    throw std::runtime_error("train_tiny_model: " + result.message);
  return result.model;
}

/// core::train_sized_synthetic_model(), throwing when training fails.
inline core::Model train_sized_model(int state_dim, int action_dim,
                                     const std::vector<int>& vae_hidden,
                                     const std::vector<int>& policy_hidden, int steps) {
  core::TrainingResult result =
      core::train_sized_synthetic_model(state_dim, action_dim, vae_hidden, policy_hidden, steps);
  if (!result.ok())
    throw std::runtime_error("train_sized_model: " + result.message);
  return std::move(result.model);
}

/// Trains and saves; returns the path.
inline std::string save_tiny_model(const std::string& path, int state_dim = 4, int action_dim = 2,
                                   std::uint64_t seed = 1, bool density = true) {
  const core::FileStatus status =
      core::save_model(path, train_tiny_model(state_dim, action_dim, seed, density));
  if (!status.ok)
    throw std::runtime_error("save_tiny_model: " + status.message);
  return path;
}

}  // namespace adr_imitation::serve_test
