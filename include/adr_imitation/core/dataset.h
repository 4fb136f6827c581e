// Transitions for offline imitation: observations, actions, episodes, source tags, rewards;
// validation before training and a summary stored with the model.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace adr_imitation::core {

/// Where a sample comes from: the few expert demonstrations (D*) or the auxiliary,
/// mixed-quality data (D^).
enum class Source : std::uint8_t { kDemonstration = 0, kSuboptimal = 1 };

/// One column per sample. `rewards` is empty or holds one reward per sample.
struct Dataset {
  Eigen::MatrixXd observations;  ///< observation_dim x size
  Eigen::MatrixXd actions;       ///< action_dim x size
  std::vector<std::int64_t> episode_ids;
  std::vector<Source> sources;
  std::vector<double> rewards;

  std::int64_t size() const { return observations.cols(); }
  int observation_dim() const { return static_cast<int>(observations.rows()); }
  int action_dim() const { return static_cast<int>(actions.rows()); }
  bool has_rewards() const { return !rewards.empty(); }

  /// Indices of the samples from `source`.
  std::vector<std::int64_t> indices_of(Source source) const;
  /// Appends `other` (same dimensions) with its episode ids offset to stay distinct.
  void append(const Dataset& other);
};

/// Thresholds of the validation checks.
struct ValidationLimits {
  double absurd_magnitude = 1e6;     ///< |value| above this is an error (unit mistakes, garbage)
  double constant_tolerance = 1e-9;  ///< a dimension whose range is below this is constant
};

/// Errors block training; warnings are reported and training proceeds.
struct ValidationReport {
  std::vector<std::string> errors;
  std::vector<std::string> warnings;
  bool ok() const { return errors.empty(); }
  /// All errors, then all warnings, one per line, prefixed "error: " / "warning: ".
  std::string to_string() const;
};

/// Checks a dataset before training: empty dataset, no demonstration samples, mismatched
/// lengths of the per-sample arrays, NaN/Inf (naming sample, dimension and episode), absurd
/// magnitudes, constant dimensions (warning).
ValidationReport validate(const Dataset& dataset, const ValidationLimits& limits = {});

/// Counts and ranges stored in the model file.
struct DatasetSummary {
  std::int64_t samples = 0;
  std::int64_t demonstration_samples = 0;
  std::int64_t suboptimal_samples = 0;
  std::int64_t episodes = 0;
  std::int64_t demonstration_episodes = 0;
  bool has_rewards = false;
  double mean_demonstration_return = 0.0;  ///< NaN without rewards
  double mean_suboptimal_return = 0.0;     ///< NaN without rewards
  Eigen::VectorXd observation_min, observation_max, action_min, action_max;
};

DatasetSummary summarize(const Dataset& dataset);

/// Sum of rewards of each episode, keyed by episode id (ids in increasing order).
std::vector<std::pair<std::int64_t, double>> episode_returns(const Dataset& dataset);

/// Affine maps between raw units and the networks' units: states are standardised with the
/// mean and standard deviation of the whole dataset (demonstrations and auxiliary data alike);
/// actions are mapped from [min, max] of the data (widened by a margin) to [-1, 1].
struct Normalizer {
  Eigen::VectorXd state_mean, state_scale;      ///< s_n = (s - mean) / scale
  Eigen::VectorXd action_center, action_scale;  ///< a_n = (a - center) / scale

  /// Fits on every sample; constant dimensions get scale 1 and a warning in `warnings`.
  static Normalizer fit(const Dataset& dataset, double action_margin,
                        std::vector<std::string>* warnings);

  Eigen::MatrixXf normalize_states(const Eigen::MatrixXd& states) const;
  Eigen::MatrixXf normalize_actions(const Eigen::MatrixXd& actions) const;
  int state_dim() const { return static_cast<int>(state_mean.size()); }
  int action_dim() const { return static_cast<int>(action_center.size()); }
};

}  // namespace adr_imitation::core
