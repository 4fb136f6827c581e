// Per-sample weights of the density weighted regression and their statistics.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "adr_imitation/core/dataset.h"

namespace adr_imitation::core {

/// How the regression weights come from the two density models.
enum class WeightMode {
  /// Reference (a): loss = lambda * mean_i(w_i) * MSE, w = log P^ - log P* per batch.
  kReferenceBatchMean,
  /// Reference (b): loss = sum_i lambda * w_i * |pi(s_i) - a_i|^2, w = log P^ - log P* per batch.
  kReferencePerSample,
  /// Stable: w = clip(log P* - log P^, 0, clip), computed once, normalised to mean 1.
  kStableClipped,
  /// Stable AWR-style: w = exp((log P* - log P^) / T) self-normalised to mean 1, clipped above.
  kStableExponential,
};

/// "reference_batch_mean", "reference_per_sample", "stable_clipped", "stable_exponential".
const char* weight_mode_name(WeightMode mode);
/// Parses a name of weight_mode_name(); false when unknown.
bool parse_weight_mode(const std::string& name, WeightMode* mode);
/// True for the two stable modes (weights computed once after the VAEs are frozen).
bool is_stable(WeightMode mode);

/// Summary of a weight vector, and how well it separates demonstration samples from the rest.
struct WeightStatistics {
  std::int64_t count = 0;
  double mean = 0.0, std = 0.0, min = 0.0, max = 0.0;
  double fraction_clipped_low = 0.0;   ///< share of samples at the lower bound (0 for clipped)
  double fraction_clipped_high = 0.0;  ///< share of samples at the upper bound
  double demonstration_mean = 0.0;     ///< mean weight of D* samples
  double suboptimal_mean = 0.0;        ///< mean weight of D^ samples
  /// P(weight of a random D* sample > weight of a random D^ sample), ties count 1/2:
  /// 1 means perfect separation, 0.5 none.
  double separation_auc = 0.5;
  /// The trust region's scale (of the demonstrations' spread; chosen on held-out
  /// demonstrations, or weight_support_scale) and bandwidth h in normalised state units (0
  /// when the region is off).
  double trust_scale = 0.0;
  double trust_bandwidth = 0.0;
  /// The held-out check's (scale, error) per candidate scale (its error at the best
  /// temperature), after (0, error) of uniform weights; empty when nothing was chosen on
  /// held-out demonstrations.
  std::vector<std::pair<double, double>> held_out_errors;
  /// The exponential weights' temperature T used (chosen on held-out demonstrations when
  /// weight_temperature is 0), and the held-out check's (T, error) per candidate temperature
  /// (its error at the best scale); empty when the temperature was not chosen.
  double temperature = 0.0;
  std::vector<std::pair<double, double>> temperature_errors;
  /// Mean trust c of the auxiliary samples: the share of them where the density ratio decides
  /// (1 when the region is off; near 0, the weights are plain BC's).
  double auxiliary_trust = 1.0;
};

/// Mean of `values` over the samples of `source` (0 when there are none).
double mean_over(const Eigen::VectorXd& values, const std::vector<Source>& sources, Source source);

/// The area under the ROC curve of `scores` for telling demonstration from suboptimal samples.
double separation_auc(const Eigen::VectorXd& scores, const std::vector<Source>& sources);

/// Statistics of `weights`, counting entries equal to `low` / `high` as clipped.
WeightStatistics weight_statistics(const Eigen::VectorXd& weights,
                                   const std::vector<Source>& sources, double low, double high);

/// Turns log density ratios d = log P* - log P^ into the stable weights of `mode` (see
/// WeightMode); `clip` bounds them above, `temperature` divides d in the exponential mode.
/// The exponential mode's self-normalisation is a mean with the per-sample `shares` (all equal
/// when empty; the trainer passes its trust region, so that the weights are measured against
/// the samples where the ratio is trusted, not against its extrapolation far from the
/// demonstrations). If every weight would be zero the result is uniform (all ones) and
/// `degenerate` is set.
Eigen::VectorXd stable_weights(const Eigen::VectorXd& log_ratio, WeightMode mode, double clip,
                               double temperature, bool* degenerate,
                               const Eigen::VectorXd& shares = Eigen::VectorXd());

/// Bounds non-negative `weights` of mean 1 by `bound` (>= 1) and keeps their mean at 1:
/// w_i' = min(c w_i, bound), with the one c >= 1 that gives mean 1 (the largest weights sit at
/// the bound, the rest grow in proportion). Normalising after clipping would push the clipped
/// weights back above the bound; this does not. When fewer than n / bound weights are positive
/// the mean cannot reach 1: every positive weight is then `bound`. `at_bound` (may be null)
/// receives the share of the samples at the bound.
Eigen::VectorXd bound_weights(const Eigen::VectorXd& weights, double bound, double* at_bound);

/// The regression's weights in a stable mode: the stable weights of `log_ratio` measured
/// against the trusted samples (shares = `trust`), plus `floor`, normalised to mean 1 over the
/// trusted samples (each counted with its trust); then, when `blend` is set, each blended
/// towards 1 (plain BC) by 1 - trust and the whole normalised to mean 1; last, bounded by
/// `clip` with bound_weights(), so that no regression weight exceeds `clip` (mean 1).
/// `trust` holds one value in [0, 1] per sample (all ones: no trust region). `raw` (may be
/// null) receives the stable weights before the floor and the blend, `at_bound` (may be null)
/// the share of the samples at the bound.
Eigen::VectorXd regression_weights(const Eigen::VectorXd& log_ratio, WeightMode mode, double clip,
                                   double temperature, double floor, const Eigen::VectorXd& trust,
                                   bool blend, bool* degenerate, Eigen::VectorXd* raw,
                                   double* at_bound = nullptr);

}  // namespace adr_imitation::core
