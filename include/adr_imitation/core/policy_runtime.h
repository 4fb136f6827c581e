// The policy of a model, ready to act on raw observations at control rate.
#pragma once

#include <Eigen/Core>

#include "adr_imitation/core/model.h"
#include "adr_imitation/core/policy.h"

namespace adr_imitation::core {

/// Normalise -> forward -> de-normalise for one observation. Every buffer is sized in the
/// constructor, so act() performs no heap allocation and never throws.
class PolicyRuntime {
 public:
  /// `model` must be consistent (load_model() guarantees it).
  explicit PolicyRuntime(const Model& model);

  int observation_dim() const { return static_cast<int>(state_mean_.size()); }
  int action_dim() const { return static_cast<int>(action_center_.size()); }

  /// Writes action_dim() values to `action` for observation_dim() values of `observation`.
  /// The caller checks finiteness of the input (the policy server's guards do).
  void act(const double* observation, double* action) const noexcept;

  /// Convenience overload; `action` must already have action_dim() entries to stay
  /// allocation-free.
  void act(const Eigen::VectorXd& observation, Eigen::VectorXd& action) const noexcept {
    act(observation.data(), action.data());
  }

 private:
  Policy<float> policy_;
  Eigen::VectorXd state_mean_, state_inverse_scale_, action_center_, action_scale_;
  mutable Eigen::VectorXf input_, output_;
};

}  // namespace adr_imitation::core
