#include "adr_imitation/serve/ood_monitor.h"

#include <algorithm>
#include <cmath>

#include "adr_imitation/core/random.h"

namespace adr_imitation::serve {

bool calibrated_threshold(const core::Model& model, double margin, double* threshold) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double q1 = model.metric(kDemoQuantile1, nan);
  const double q50 = model.metric(kDemoQuantile50, nan);
  if (!std::isfinite(q1) || !std::isfinite(q50))
    return false;
  *threshold = q1 - margin * std::max(q50 - q1, 0.0);
  return true;
}

OodMonitor::OodMonitor(const core::Model& model, int samples, std::uint64_t seed)
    : vae_(model.expert_vae_config),
      samples_(std::max(1, samples)),
      state_mean_(model.normalizer.state_mean),
      state_inverse_scale_(model.normalizer.state_scale.cwiseInverse()),
      action_center_(model.normalizer.action_center),
      action_inverse_scale_(model.normalizer.action_scale.cwiseInverse()),
      observation_min_(model.dataset_summary.observation_min),
      observation_max_(model.dataset_summary.observation_max),
      state_(model.observation_dim, 1),
      action_(model.action_dim, 1),
      noise_(vae_.latent_dim(), samples_),
      log_density_(1) {
  vae_.parameters() = model.expert_vae_parameters;
  core::Rng rng(seed);
  rng.fill_normal(noise_);
  if (observation_min_.size() != state_mean_.size() ||
      observation_max_.size() != state_mean_.size()) {
    // no stored range: every state counts as supported
    observation_min_.setConstant(state_mean_.size(), -std::numeric_limits<double>::infinity());
    observation_max_.setConstant(state_mean_.size(), std::numeric_limits<double>::infinity());
  }
}

double OodMonitor::log_density(const double* observation, const double* action) noexcept {
  const Eigen::Map<const Eigen::VectorXd> s(observation, state_mean_.size());
  const Eigen::Map<const Eigen::VectorXd> a(action, action_center_.size());
  state_.col(0) = ((s - state_mean_).cwiseProduct(state_inverse_scale_)).cast<float>();
  action_.col(0) = ((a - action_center_).cwiseProduct(action_inverse_scale_)).cast<float>();
  vae_.log_density(state_, action_, noise_, samples_, log_density_);
  return static_cast<double>(log_density_(0));
}

double OodMonitor::state_support(const double* observation) const noexcept {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < state_mean_.size(); ++i) {
    const double outside =
        std::max(observation_min_(i) - observation[i], observation[i] - observation_max_(i));
    worst = std::max(worst, outside * state_inverse_scale_(i));
  }
  return worst;
}

OodEvaluation OodMonitor::evaluate(const double* observation, const double* action,
                                   double threshold, double max_support) noexcept {
  OodEvaluation ood;
  ood.evaluated = true;
  ood.log_density = log_density(observation, action);
  ood.state_support = state_support(observation);
  ood.low_density = std::isfinite(threshold) && !(ood.log_density >= threshold);
  ood.outside_support = max_support > 0.0 && ood.state_support > max_support;
  ood.out_of_distribution = ood.low_density || ood.outside_support;
  return ood;
}

}  // namespace adr_imitation::serve
