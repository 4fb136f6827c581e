// DemoDICE (Kim et al., ICLR 2022), a reward-free peer of ADR from the DICE family, in the same
// trainer: stationary distribution correction estimation with the demonstrations as the target
// and the whole dataset (demonstrations and auxiliary data, the "union") as the data.
//
// 1. A discriminator c(s, a) = sigmoid(z(s, a)) learns to tell the demonstrations from the
//    union by logistic regression; its logit z = log(c / (1 - c)) is the reward r(s, a), the
//    log ratio of the expert's to the union's state-action distribution (clipped to
//    [-kDemoDiceMaxReward, kDemoDiceMaxReward]).
// 2. A value network nu(s) minimises, over transitions (s, a, s') of the union and initial
//    states s0 of its episodes,
//      L(nu) = (1 - gamma) mean nu(s0) + (1 + alpha) log mean exp(A / (1 + alpha)),
//      A(s, a, s') = r(s, a) + gamma nu(s') - nu(s),
//    the dual of matching the demonstrations' distribution with a KL penalty alpha towards
//    the union's. The last step of an episode takes s' = s (episodes end by a time limit).
// 3. The policy regresses the union with the weights w = exp(A / (1 + alpha)) of the final nu,
//    normalised to mean 1: the stationary distribution ratio d*(s, a) / d_union(s, a).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "adr_imitation/core/adam.h"
#include "adr_imitation/core/mlp.h"
#include "adr_imitation/core/random.h"

namespace adr_imitation::core {

/// Bound of the reward |r| = |z|: a discriminator that separates perfectly does not make the
/// exponential weights overflow.
inline constexpr float kDemoDiceMaxReward = 10.0f;

/// The discriminator's logistic loss mean_expert softplus(-z) + mean_union softplus(z); with
/// non-null gradients also dLoss/dz of each logit.
double demodice_discriminator_loss(const Eigen::VectorXf& expert_logits,
                                   const Eigen::VectorXf& union_logits,
                                   Eigen::VectorXf* expert_gradient,
                                   Eigen::VectorXf* union_gradient);

/// The value loss L(nu) for a batch of initial-state values nu(s0), and of transitions with
/// values nu(s), nu(s') and rewards r; with non-null gradients also dL/dnu(s0), dL/dnu(s) and
/// dL/dnu(s'). The log-mean-exp is computed without overflow.
double demodice_value_loss(const Eigen::VectorXf& initial_values, const Eigen::VectorXf& values,
                           const Eigen::VectorXf& next_values, const Eigen::VectorXf& rewards,
                           double gamma, double alpha, Eigen::VectorXf* initial_gradient,
                           Eigen::VectorXf* value_gradient, Eigen::VectorXf* next_gradient);

/// w = exp(A / (1 + alpha)) normalised to mean 1 (computed relative to the largest A).
Eigen::VectorXd demodice_weights(const Eigen::VectorXd& advantages, double alpha);

/// The WGAN-GP gradient penalty of a network with ReLU hidden layers and one linear output at
/// the columns x_k of `points`: P = mean_k (||grad_x f(x_k)|| - 1)^2. When `gradients` is not
/// null, ADDS coefficient * dP/dparameters to it (in the layout of Mlp; the biases get none:
/// they change the input gradient only through which units are active). Returns P.
/// DemoDICE's paper applies it, with coefficient 10, to its discriminator at points between
/// demonstration and dataset samples, which keeps the reward from saturating.
double relu_input_gradient_penalty(const MlpShape& shape, const float* parameters,
                                   const Eigen::MatrixXf& points, double coefficient,
                                   float* gradients);

/// A network with one output, its parameters, gradients and Adam optimiser: DemoDICE's
/// discriminator (inputs [state; action]) and its value network (inputs: state).
class ScalarNetwork {
 public:
  ScalarNetwork() = default;
  /// ReLU hidden layers, one linear output.
  ScalarNetwork(int input_dim, const std::vector<int>& hidden, double learning_rate, Rng& rng);
  ScalarNetwork(const ScalarNetwork&) = delete;
  ScalarNetwork& operator=(const ScalarNetwork&) = delete;

  /// The outputs of the columns of `inputs` (the forward pass a following backward() uses).
  const Eigen::MatrixXf& forward(const Eigen::MatrixXf& inputs) { return network_.forward(inputs); }
  /// Sets gradients() to d(sum_k output_gradient(k) * output(k))/dparameters for the last
  /// forward pass.
  void backward(const Eigen::VectorXf& output_gradient);
  /// One Adam step along gradients().
  void step() { optimizer_.step(parameters_, gradients_); }
  /// The outputs of many columns, in chunks (no gradient).
  Eigen::VectorXd evaluate(const Eigen::MatrixXf& inputs, Eigen::Index chunk = 4096);

  /// Adds coefficient * the gradient penalty's parameter gradient at `points` to gradients()
  /// (relu_input_gradient_penalty); returns the penalty.
  double add_gradient_penalty(const Eigen::MatrixXf& points, double coefficient) {
    return relu_input_gradient_penalty(network_.shape(), parameters_.data(), points, coefficient,
                                       gradients_.data());
  }

  Eigen::VectorXf& parameters() { return parameters_; }
  const Eigen::VectorXf& gradients() const { return gradients_; }
  const MlpShape& shape() const { return network_.shape(); }

 private:
  Mlp<float> network_;
  Eigen::VectorXf parameters_, gradients_;
  Adam<float> optimizer_;
  Eigen::MatrixXf output_gradient_;
};

/// The transitions of a dataset whose episodes are contiguous runs of columns: next[i] = i + 1
/// within an episode and i at its last step; `initial` the first column of every episode.
struct Transitions {
  std::vector<std::int64_t> next, initial;
};
Transitions transitions_of(const std::vector<std::int64_t>& episode_ids);

}  // namespace adr_imitation::core
