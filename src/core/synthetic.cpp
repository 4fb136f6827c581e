#include "adr_imitation/core/synthetic.h"

#include <cmath>

#include "adr_imitation/core/random.h"

namespace adr_imitation::core {

namespace {

constexpr double kWalkDecay = 0.9;
constexpr double kWalkNoise = 0.45;

Eigen::MatrixXd random_matrix(Rng& rng, int rows, int cols, double scale) {
  Eigen::MatrixXd m(rows, cols);
  rng.fill_normal(m);
  return m * scale;
}

}  // namespace

Eigen::MatrixXd SyntheticProblem::expert_actions(const Eigen::MatrixXd& states) const {
  return ((expert_weight * states).colwise() + expert_bias).array().tanh().matrix();
}

SyntheticProblem make_synthetic_problem(const SyntheticProblemConfig& config) {
  SyntheticProblem problem;
  problem.config = config;
  Rng rng(config.seed);
  const int s = config.state_dim;
  const int a = config.action_dim;
  const double gain = 1.2 / std::sqrt(static_cast<double>(s));
  problem.expert_weight = random_matrix(rng, a, s, gain);
  problem.expert_bias = random_matrix(rng, a, 1, 0.2);
  const Eigen::MatrixXd wrong_weight = random_matrix(rng, a, s, gain);
  const Eigen::VectorXd wrong_bias = random_matrix(rng, a, 1, 0.5);
  const double stationary_std = kWalkNoise / std::sqrt(1.0 - kWalkDecay * kWalkDecay);

  const int episodes = config.demonstration_episodes + config.suboptimal_episodes;
  const std::int64_t total = static_cast<std::int64_t>(episodes) * config.episode_length;
  Dataset& data = problem.dataset;
  data.observations.resize(s, total);
  data.actions.resize(a, total);
  std::int64_t column = 0;
  for (int episode = 0; episode < episodes; ++episode) {
    const bool demo = episode < config.demonstration_episodes;
    // behaviour of this episode: 0 expert, 1 wrong controller, 2 random
    int behaviour = 0;
    if (!demo) {
      const double u = rng.uniform();
      behaviour =
          u < config.expert_share ? 0 : (u < config.expert_share + config.wrong_share ? 1 : 2);
    }
    const double noise = demo ? config.demonstration_noise : config.suboptimal_expert_noise;
    Eigen::VectorXd state = random_matrix(rng, s, 1, stationary_std);
    for (int t = 0; t < config.episode_length; ++t, ++column) {
      Eigen::VectorXd expert = (problem.expert_weight * state + problem.expert_bias).array().tanh();
      Eigen::VectorXd action(a);
      if (behaviour == 0) {
        action = (expert + random_matrix(rng, a, 1, noise)).cwiseMax(-1.0).cwiseMin(1.0);
      } else if (behaviour == 1) {
        action = (wrong_weight * state + wrong_bias).array().tanh();
      } else {
        for (int j = 0; j < a; ++j)
          action(j) = rng.uniform(-1.0, 1.0);
      }
      data.observations.col(column) = state;
      data.actions.col(column) = action;
      data.episode_ids.push_back(episode);
      data.sources.push_back(demo ? Source::kDemonstration : Source::kSuboptimal);
      data.rewards.push_back(-(action - expert).squaredNorm());
      state = kWalkDecay * state + random_matrix(rng, s, 1, kWalkNoise);
    }
  }
  problem.test_states = random_matrix(rng, s, config.test_states, stationary_std);
  return problem;
}

double expert_action_error(const SyntheticProblem& problem,
                           const std::function<void(const double*, double*)>& policy) {
  const Eigen::MatrixXd expert = problem.expert_actions(problem.test_states);
  Eigen::VectorXd action(problem.config.action_dim);
  double total = 0.0;
  for (Eigen::Index i = 0; i < problem.test_states.cols(); ++i) {
    const Eigen::VectorXd state = problem.test_states.col(i);
    policy(state.data(), action.data());
    total += (action - expert.col(i)).squaredNorm();
  }
  return total / (problem.test_states.cols() * problem.config.action_dim);
}

TrainingResult train_sized_synthetic_model(int state_dim, int action_dim,
                                           const std::vector<int>& vae_hidden,
                                           const std::vector<int>& policy_hidden,
                                           std::int64_t steps) {
  SyntheticProblemConfig problem_config;
  problem_config.state_dim = state_dim;
  problem_config.action_dim = action_dim;
  problem_config.suboptimal_episodes = 20;
  const SyntheticProblem problem = make_synthetic_problem(problem_config);
  TrainerConfig config = TrainerConfig::quick();
  config.vae_hidden = vae_hidden;
  config.policy_hidden = policy_hidden;
  config.vae_steps = steps;
  config.policy_steps = steps;
  return train(problem.dataset, config);
}

}  // namespace adr_imitation::core
