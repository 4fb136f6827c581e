#include "adr_imitation/core/weighting.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>

namespace adr_imitation::core {

const char* weight_mode_name(WeightMode mode) {
  switch (mode) {
    case WeightMode::kReferenceBatchMean:
      return "reference_batch_mean";
    case WeightMode::kReferencePerSample:
      return "reference_per_sample";
    case WeightMode::kStableClipped:
      return "stable_clipped";
    case WeightMode::kStableExponential:
      return "stable_exponential";
  }
  return "unknown";
}

bool parse_weight_mode(const std::string& name, WeightMode* mode) {
  for (WeightMode candidate : {WeightMode::kReferenceBatchMean, WeightMode::kReferencePerSample,
                               WeightMode::kStableClipped, WeightMode::kStableExponential}) {
    if (name == weight_mode_name(candidate)) {
      *mode = candidate;
      return true;
    }
  }
  return false;
}

bool is_stable(WeightMode mode) {
  return mode == WeightMode::kStableClipped || mode == WeightMode::kStableExponential;
}

double mean_over(const Eigen::VectorXd& values, const std::vector<Source>& sources, Source source) {
  double sum = 0.0;
  std::int64_t count = 0;
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (sources[i] == source) {
      sum += values(i);
      ++count;
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

double separation_auc(const Eigen::VectorXd& scores, const std::vector<Source>& sources) {
  // Mann-Whitney U through ranks (average rank for ties)
  const Eigen::Index n = scores.size();
  std::vector<Eigen::Index> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](Eigen::Index a, Eigen::Index b) { return scores(a) < scores(b); });
  double demo_rank_sum = 0.0;
  double demo_count = 0.0;
  for (Eigen::Index start = 0; start < n;) {
    Eigen::Index end = start;
    while (end + 1 < n && scores(order[end + 1]) == scores(order[start]))
      ++end;
    const double rank = 0.5 * static_cast<double>(start + end) + 1.0;
    for (Eigen::Index k = start; k <= end; ++k) {
      if (sources[order[k]] == Source::kDemonstration) {
        demo_rank_sum += rank;
        demo_count += 1.0;
      }
    }
    start = end + 1;
  }
  const double other_count = static_cast<double>(n) - demo_count;
  if (demo_count == 0.0 || other_count == 0.0)
    return 0.5;
  return (demo_rank_sum - demo_count * (demo_count + 1.0) / 2.0) / (demo_count * other_count);
}

WeightStatistics weight_statistics(const Eigen::VectorXd& weights,
                                   const std::vector<Source>& sources, double low, double high) {
  WeightStatistics stats;
  stats.count = weights.size();
  if (weights.size() == 0)
    return stats;
  stats.mean = weights.mean();
  stats.std = std::sqrt((weights.array() - stats.mean).square().mean());
  stats.min = weights.minCoeff();
  stats.max = weights.maxCoeff();
  double demo_sum = 0.0, sub_sum = 0.0;
  std::int64_t demo_count = 0, sub_count = 0, at_low = 0, at_high = 0;
  for (Eigen::Index i = 0; i < weights.size(); ++i) {
    if (weights(i) <= low)
      ++at_low;
    if (weights(i) >= high)
      ++at_high;
    if (sources[i] == Source::kDemonstration) {
      demo_sum += weights(i);
      ++demo_count;
    } else {
      sub_sum += weights(i);
      ++sub_count;
    }
  }
  stats.fraction_clipped_low = static_cast<double>(at_low) / weights.size();
  stats.fraction_clipped_high = static_cast<double>(at_high) / weights.size();
  stats.demonstration_mean = demo_count > 0 ? demo_sum / demo_count : 0.0;
  stats.suboptimal_mean = sub_count > 0 ? sub_sum / sub_count : 0.0;
  stats.separation_auc = separation_auc(weights, sources);
  return stats;
}

Eigen::VectorXd stable_weights(const Eigen::VectorXd& log_ratio, WeightMode mode, double clip,
                               double temperature, bool* degenerate,
                               const Eigen::VectorXd& shares) {
  Eigen::VectorXd weights(log_ratio.size());
  if (degenerate != nullptr)
    *degenerate = false;
  if (mode == WeightMode::kStableExponential) {
    // exp(d / T) / mean(exp(d / T)) through a stable log-mean-exp (the mean weighted by
    // `shares`), then clipped
    const Eigen::ArrayXd scaled = log_ratio.array() / temperature;
    const bool shared = shares.size() == log_ratio.size() && shares.sum() > 0.0;
    const Eigen::ArrayXd share =
        shared ? Eigen::ArrayXd(shares.array().max(0.0)) : Eigen::ArrayXd::Ones(log_ratio.size());
    // log(sum_i s_i exp(x_i) / sum_i s_i), shifted by the largest term
    const Eigen::ArrayXd shifted = scaled + share.log();
    const double max_value = shifted.maxCoeff();
    const double log_mean =
        max_value + std::log((shifted - max_value).exp().sum()) - std::log(share.sum());
    weights = (scaled - log_mean).exp().min(clip).matrix();
    return weights;
  }
  weights = log_ratio.array().max(0.0).min(clip).matrix();
  const double mean = weights.mean();
  if (!(mean > 0.0)) {
    if (degenerate != nullptr)
      *degenerate = true;
    return Eigen::VectorXd::Ones(log_ratio.size());
  }
  return weights;
}

Eigen::VectorXd bound_weights(const Eigen::VectorXd& weights, double bound, double* at_bound) {
  const Eigen::Index n = weights.size();
  if (at_bound != nullptr)
    *at_bound = 0.0;
  if (n == 0)
    return weights;
  // descending order; k weights at the bound and the rest scaled by c:
  // k * bound + c * (sum of the rest) = n, valid once c * (largest of the rest) <= bound
  std::vector<double> sorted(weights.data(), weights.data() + n);
  std::sort(sorted.begin(), sorted.end(), std::greater<double>());
  // suffix sums from the smallest up: subtracting the largest from the total would leave
  // rounding error in place of a tiny rest
  std::vector<double> suffix(static_cast<std::size_t>(n) + 1, 0.0);
  for (Eigen::Index k = n - 1; k >= 0; --k)
    suffix[static_cast<std::size_t>(k)] =
        suffix[static_cast<std::size_t>(k) + 1] + sorted[static_cast<std::size_t>(k)];
  const double total = static_cast<double>(n);
  double scale = 0.0, rest = 0.0;
  Eigen::Index clipped = 0;
  for (; clipped < n; ++clipped) {
    rest = suffix[static_cast<std::size_t>(clipped)];
    if (!(rest > 0.0))
      break;
    scale = (total - static_cast<double>(clipped) * bound) / rest;
    if (scale * sorted[static_cast<std::size_t>(clipped)] <= bound)
      break;
  }
  Eigen::VectorXd bounded(n);
  if (clipped == n || !(rest > 0.0) || !std::isfinite(scale)) {
    // too few positive weights to reach mean 1
    bounded = (weights.array() > 0.0).select(Eigen::VectorXd::Constant(n, bound), 0.0);
  } else {
    // the `clipped` largest sit at the bound (compared, not scaled: c may be huge when the
    // rest is tiny), the others scale by c
    const double threshold = clipped > 0 ? sorted[static_cast<std::size_t>(clipped - 1)]
                                         : std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < n; ++i)
      bounded(i) = weights(i) >= threshold ? bound : std::min(scale * weights(i), bound);
  }
  if (at_bound != nullptr)
    *at_bound = static_cast<double>((bounded.array() >= bound).count()) / total;
  return bounded;
}

Eigen::VectorXd regression_weights(const Eigen::VectorXd& log_ratio, WeightMode mode, double clip,
                                   double temperature, double floor, const Eigen::VectorXd& trust,
                                   bool blend, bool* degenerate, Eigen::VectorXd* raw,
                                   double* at_bound) {
  const Eigen::VectorXd stable =
      stable_weights(log_ratio, mode, clip, temperature, degenerate, trust);
  if (raw != nullptr)
    *raw = stable;
  // normalised to mean 1 (over the trusted samples) so the learning rate means the same as in BC
  const Eigen::VectorXd floored = stable.array() + floor;
  Eigen::VectorXd weights = floored / (floored.dot(trust) / trust.sum());
  if (blend) {
    weights = (trust.array() * weights.array() + (1.0 - trust.array())).matrix();
    weights /= weights.mean();
  }
  return bound_weights(weights, clip, at_bound);
}

}  // namespace adr_imitation::core
