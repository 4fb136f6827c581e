// Deterministic tanh policy network and its (weighted) regression loss.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "adr_imitation/core/mlp.h"

namespace adr_imitation::core {

/// The policy's network shape: [state] -> hidden (ReLU) -> action -> tanh * action_scale.
MlpShape policy_shape(int state_dim, int action_dim, const std::vector<int>& hidden,
                      double action_scale = 1.0);

/// A deterministic policy pi(s) with its own parameter and gradient storage.
template <typename Scalar>
class Policy {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  Policy() = default;
  explicit Policy(const MlpShape& shape);
  Policy(const Policy& other);
  Policy& operator=(const Policy& other);

  const MlpShape& shape() const { return network_.shape(); }
  void initialize(Rng& rng) { network_.initialize(rng); }
  Vector& parameters() { return parameters_; }
  const Vector& parameters() const { return parameters_; }
  Vector& gradients() { return gradients_; }
  void zero_gradients() { gradients_.setZero(); }

  /// Batched actions for the states' columns.
  const Matrix& forward(const Matrix& states) { return network_.forward(states); }

  /// Weighted squared error  factor / (batch * action_dim) * sum_i w_i |pi(s_i) - a_i|^2
  /// (w_i = 1 when `weights` is null). Returns the loss; with `accumulate_gradient` adds its
  /// gradient to gradients().
  double weighted_squared_error(const Matrix& states, const Matrix& actions, const Vector* weights,
                                double factor, bool accumulate_gradient);
  /// The same for the states of the last forward(), without running the network again (for a
  /// caller that needs the actions before it knows the weights).
  double weighted_squared_error_of_forward(const Matrix& actions, const Vector* weights,
                                           double factor, bool accumulate_gradient);

  /// Single-sample action, no heap allocation (buffers were sized at construction).
  void act(const Scalar* state, Scalar* action) const {
    network_.forward_single(state, action, workspace_);
  }

 private:
  Mlp<Scalar> network_;
  Vector parameters_;
  Vector gradients_;
  Matrix residual_;
  mutable std::vector<Vector> workspace_;
};

extern template class Policy<float>;
extern template class Policy<double>;

}  // namespace adr_imitation::core
