// Summary statistics shared by the trainer and the command-line tools (scores over seeds,
// errors over runs, quantiles of distances).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace adr_imitation::core {

/// Mean and population standard deviation of a sample.
struct MeanStd {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double std = std::numeric_limits<double>::quiet_NaN();
};

/// Mean and population standard deviation (divides by n) of `values`; both NaN when empty.
/// NaN entries propagate, so a failed run shows in the summary instead of vanishing.
inline MeanStd mean_and_std(const std::vector<double>& values) {
  MeanStd result;
  if (values.empty())
    return result;
  const double n = static_cast<double>(values.size());
  double sum = 0.0;
  for (double value : values)
    sum += value;
  result.mean = sum / n;
  double squares = 0.0;
  for (double value : values)
    squares += (value - result.mean) * (value - result.mean);
  result.std = std::sqrt(squares / n);
  return result;
}

/// The q-quantile (0 <= q <= 1) of `values` by linear interpolation between order statistics;
/// NaN when empty. Takes a copy, which it sorts.
inline double quantile(Eigen::VectorXd values, double q) {
  if (values.size() == 0)
    return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.data(), values.data() + values.size());
  const double position = q * static_cast<double>(values.size() - 1);
  const auto low = static_cast<Eigen::Index>(std::floor(position));
  const Eigen::Index high = std::min<Eigen::Index>(low + 1, values.size() - 1);
  const double fraction = position - static_cast<double>(low);
  return values(low) * (1.0 - fraction) + values(high) * fraction;
}

}  // namespace adr_imitation::core
