#include "adr_imitation/core/policy_runtime.h"

namespace adr_imitation::core {

PolicyRuntime::PolicyRuntime(const Model& model)
    : policy_(model.policy_shape),
      state_mean_(model.normalizer.state_mean),
      state_inverse_scale_(model.normalizer.state_scale.cwiseInverse()),
      action_center_(model.normalizer.action_center),
      action_scale_(model.normalizer.action_scale),
      input_(model.observation_dim),
      output_(model.action_dim) {
  policy_.parameters() = model.policy_parameters;
}

void PolicyRuntime::act(const double* observation, double* action) const noexcept {
  const Eigen::Map<const Eigen::VectorXd> raw(observation, state_mean_.size());
  input_ = ((raw - state_mean_).cwiseProduct(state_inverse_scale_)).cast<float>();
  policy_.act(input_.data(), output_.data());
  Eigen::Map<Eigen::VectorXd>(action, action_center_.size()) =
      action_center_ + action_scale_.cwiseProduct(output_.cast<double>());
}

}  // namespace adr_imitation::core
