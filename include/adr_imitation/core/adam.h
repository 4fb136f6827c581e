// Adam with PyTorch's semantics (torch.optim.Adam, amsgrad=False).
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace adr_imitation::core {

/// Hyperparameters of Adam; the defaults are PyTorch's.
struct AdamConfig {
  double learning_rate = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
  double weight_decay = 0.0;  ///< L2 penalty added to the gradient (torch's weight_decay)
};

/// Adam over one flat parameter vector:
///   g += wd * p; m = b1 m + (1-b1) g; v = b2 v + (1-b2) g^2;
///   p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
template <typename Scalar>
class Adam {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  Adam() = default;
  Adam(Eigen::Index size, AdamConfig config);

  /// One update of `parameters` from `gradients` (same size as the constructor's). Float runs
  /// one fused pass per segment, vectorised for the ISA the products use (core/gemm.h; the
  /// same bits on each); double runs the same operations by Eigen.
  void step(Eigen::Ref<Vector> parameters, const Eigen::Ref<const Vector>& gradients);

  std::int64_t steps() const { return step_count_; }
  const AdamConfig& config() const { return config_; }
  void set_learning_rate(double learning_rate) { config_.learning_rate = learning_rate; }

 private:
  AdamConfig config_;
  Vector first_moment_;
  Vector second_moment_;
  std::int64_t step_count_ = 0;
};

/// Learning rate of step `step` (1..steps) of a half-cosine annealing from `base` to 0:
/// base * (1 + cos(pi * (step - 1) / steps)) / 2; step 1 gets `base`, the last step
/// base * (1 - cos(pi / steps)) / 2 > 0.
double cosine_learning_rate(double base, std::int64_t step, std::int64_t steps);

extern template class Adam<float>;
extern template class Adam<double>;

}  // namespace adr_imitation::core
