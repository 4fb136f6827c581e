// Out-of-distribution monitor: log P*(pi(s)|s) under the model's expert VAE, evaluated with
// preallocated buffers and a fixed noise draw (deterministic, allocation-free), and a state
// support score from the training data's observation range.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "adr_imitation/core/model.h"
#include "adr_imitation/core/vae.h"

namespace adr_imitation::serve {

/// Metric names of the calibration quantiles the trainer stores in the model.
inline constexpr const char* kDemoQuantile1 = "expert_log_density/policy_on_demo_q1";
inline constexpr const char* kDemoQuantile5 = "expert_log_density/policy_on_demo_q5";
inline constexpr const char* kDemoQuantile50 = "expert_log_density/policy_on_demo_q50";

/// Default threshold from the model's stored quantiles of log P*(pi(s)|s), the policy's own actions
/// at the demonstration states (the quantity the monitor watches):
/// q1 - margin * (q50 - q1). False (and `threshold` untouched) when the model has none.
bool calibrated_threshold(const core::Model& model, double margin, double* threshold);

/// One evaluation of the OOD monitor.
struct OodEvaluation {
  bool evaluated = false;
  bool out_of_distribution = false;
  double log_density = 0.0;      ///< log P*(pi(s)|s), valid when evaluated
  double state_support = 0.0;    ///< std outside the training range, valid when evaluated
  bool low_density = false;      ///< log_density below the threshold (or NaN)
  bool outside_support = false;  ///< state_support above ood_max_state_support
};

class OodMonitor {
 public:
  /// `model` must have density models (has_density_models) and be consistent. `samples`
  /// importance samples (>= 1) with noise drawn once from `seed`.
  OodMonitor(const core::Model& model, int samples, std::uint64_t seed);

  int samples() const { return samples_; }

  /// log P*(action|observation) in raw units (both normalised as in training). No heap
  /// allocation after the first call (the first call sizes the VAE's caches).
  double log_density(const double* observation, const double* action) noexcept;

  /// 0 when every value lies within the training data's observation range; otherwise the
  /// largest distance outside it in units of the normaliser's scale (standard deviations).
  double state_support(const double* observation) const noexcept;

  /// Both scores of `action` in `observation` and the verdict: out of distribution when the
  /// log density is below `threshold` (NaN density included; a NaN threshold never flags) or
  /// the state lies more than `max_support` std outside the data (0 disables that test).
  OodEvaluation evaluate(const double* observation, const double* action, double threshold,
                         double max_support) noexcept;

 private:
  core::ConditionalVae<float> vae_;
  int samples_;
  Eigen::VectorXd state_mean_, state_inverse_scale_, action_center_, action_inverse_scale_;
  Eigen::VectorXd observation_min_, observation_max_;
  Eigen::MatrixXf state_, action_, noise_;
  Eigen::VectorXf log_density_;
};

}  // namespace adr_imitation::serve
