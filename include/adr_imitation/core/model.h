// Everything a trained controller needs at run time, and what produced it.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "adr_imitation/core/dataset.h"
#include "adr_imitation/core/mlp.h"
#include "adr_imitation/core/trainer_config.h"
#include "adr_imitation/core/vae.h"

namespace adr_imitation::core {

using Metrics = std::vector<std::pair<std::string, double>>;

/// Appends each metric of `more` whose name `metrics` does not hold yet (the first value of a
/// name wins), so that metric names stay unique.
void add_new_metrics(Metrics& metrics, const Metrics& more);

/// A trained model: policy and normaliser (enough to act), both density models when the
/// algorithm trained them (for out-of-distribution monitoring), the training config, a dataset
/// summary, metrics, and the data spec (how observations were composed, opaque text).
struct Model {
  int observation_dim = 0;
  int action_dim = 0;
  Normalizer normalizer;
  MlpShape policy_shape;
  Eigen::VectorXf policy_parameters;
  bool has_density_models = false;
  VaeConfig expert_vae_config;
  Eigen::VectorXf expert_vae_parameters;
  VaeConfig suboptimal_vae_config;
  Eigen::VectorXf suboptimal_vae_parameters;
  KeyValues training_config;
  DatasetSummary dataset_summary;
  Metrics metrics;
  std::string data_spec;

  /// Value of a metric, or `fallback` when absent.
  double metric(const std::string& name, double fallback) const;
  /// Empty when every stored dimension agrees and every value is finite; otherwise what is
  /// wrong.
  std::string check_consistency() const;
  /// Empty when the normaliser, the policy and the density models hold only finite values (and
  /// positive scales); otherwise which part does not, and the first bad index.
  std::string check_finite() const;
  /// Empty when the model maps `observation_dim` inputs to `action_dim` outputs; otherwise a
  /// "wrong dimensions" message with both.
  std::string check_dimensions(int observation_dim, int action_dim) const;
};

}  // namespace adr_imitation::core
