// Networks with one output (ReLU hidden layers, a linear output) as the reward-free peers use
// them: discriminators and value functions, each with its own parameters and optimiser, the
// logistic helpers of their losses, and the gradient penalty that keeps such a network smooth.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "adr_imitation/core/adam.h"
#include "adr_imitation/core/mlp.h"
#include "adr_imitation/core/random.h"

namespace adr_imitation::core {

/// log(1 + exp(x)) without overflow.
inline double softplus(double x) {
  return x > 0 ? x + std::log1p(std::exp(-x)) : std::log1p(std::exp(x));
}
inline double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}

/// The WGAN-GP gradient penalty of a network with ReLU hidden layers and one linear output at
/// the columns x_k of `points`: P = mean_k (||grad_x f(x_k)|| - 1)^2. When `gradients` is not
/// null, ADDS coefficient * dP/dparameters to it (in the layout of Mlp; the biases get none:
/// they change the input gradient only through which units are active). Returns P.
/// DemoDICE's paper applies it, with coefficient 10, to its discriminator at points between
/// demonstration and dataset samples, which keeps the reward from saturating.
double relu_input_gradient_penalty(const MlpShape& shape, const float* parameters,
                                   const Eigen::MatrixXf& points, double coefficient,
                                   float* gradients);

/// A network with one output, its parameters, gradients and Adam optimiser: the
/// discriminators of DWBC and DemoDICE and DemoDICE's value network.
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

}  // namespace adr_imitation::core
