// A synthetic offline-imitation problem with a known expert, for tests and the benchmark
// table of the learning core (no simulator needed).
#pragma once

#include <cstdint>
#include <functional>

#include <Eigen/Core>

#include "adr_imitation/core/dataset.h"
#include "adr_imitation/core/trainer.h"

namespace adr_imitation::core {

/// States follow a random walk per episode; the expert acts a*(s) = tanh(W s + b). Auxiliary
/// episodes come from a mixture of behaviours: the expert with noise, a "wrong" controller
/// tanh(W' s + b') and uniform random actions. Reward -|a - a*(s)|^2 per step.
struct SyntheticProblemConfig {
  int state_dim = 8;
  int action_dim = 2;
  int episode_length = 50;
  int demonstration_episodes = 2;
  int suboptimal_episodes = 120;
  double expert_share = 0.3;  ///< share of auxiliary episodes played by the noisy expert
  double wrong_share = 0.4;   ///< share played by the wrong controller; the rest is random
  double demonstration_noise = 0.02;
  double suboptimal_expert_noise = 0.1;
  int test_states = 2000;
  std::uint64_t seed = 1;
};

struct SyntheticProblem {
  SyntheticProblemConfig config;
  Dataset dataset;
  Eigen::MatrixXd test_states;    ///< drawn from the states' stationary distribution
  Eigen::MatrixXd expert_weight;  ///< W
  Eigen::VectorXd expert_bias;    ///< b

  /// a*(s) for every column of `states`.
  Eigen::MatrixXd expert_actions(const Eigen::MatrixXd& states) const;
};

SyntheticProblem make_synthetic_problem(const SyntheticProblemConfig& config);

/// Mean over test states of |policy(s) - a*(s)|^2 / action_dim.
double expert_action_error(const SyntheticProblem& problem,
                           const std::function<void(const double*, double*)>& policy);

/// ADR (with density models) of the given network sizes trained for `steps` VAE and policy
/// steps on a synthetic problem with `state_dim` -> `action_dim` (quick preset otherwise): the
/// model of the serving tests and benchmarks, whose cost depends on the sizes, not the weights.
TrainingResult train_sized_synthetic_model(int state_dim, int action_dim,
                                           const std::vector<int>& vae_hidden,
                                           const std::vector<int>& policy_hidden,
                                           std::int64_t steps);

}  // namespace adr_imitation::core
