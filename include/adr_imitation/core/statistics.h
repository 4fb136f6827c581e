// Summary statistics shared by the command-line tools (scores over seeds, errors over runs).
#pragma once

#include <cmath>
#include <limits>
#include <vector>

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

}  // namespace adr_imitation::core
