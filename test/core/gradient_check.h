// Central finite differences for the gradient checks (double precision).
#pragma once

#include <functional>

#include <Eigen/Core>

namespace adr_imitation::core::testing {

/// Largest |analytic - numeric| / max(1, |numeric|) over every entry of `point`, where numeric
/// is the central difference of `loss` with step `step`. `point` is restored afterwards.
inline double max_gradient_error(Eigen::VectorXd& point, const Eigen::VectorXd& analytic,
                                 const std::function<double()>& loss, double step = 1e-6) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < point.size(); ++i) {
    const double saved = point(i);
    point(i) = saved + step;
    const double up = loss();
    point(i) = saved - step;
    const double down = loss();
    point(i) = saved;
    const double numeric = (up - down) / (2.0 * step);
    const double error = std::abs(analytic(i) - numeric) / std::max(1.0, std::abs(numeric));
    worst = std::max(worst, error);
  }
  return worst;
}

}  // namespace adr_imitation::core::testing
