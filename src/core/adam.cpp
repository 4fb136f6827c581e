#include "adr_imitation/core/adam.h"

#include <algorithm>
#include <cmath>

#include "adr_imitation/core/thread_pool.h"

namespace adr_imitation::core {

double cosine_learning_rate(double base, std::int64_t step, std::int64_t steps) {
  const double progress = static_cast<double>(step - 1) / static_cast<double>(steps);
  return base * 0.5 * (1.0 + std::cos(3.14159265358979323846 * progress));
}

template <typename Scalar>
Adam<Scalar>::Adam(Eigen::Index size, AdamConfig config)
    : config_(config),
      first_moment_(Vector::Zero(size)),
      second_moment_(Vector::Zero(size)),
      work_(size) {}

template <typename Scalar>
void Adam<Scalar>::step(Eigen::Ref<Vector> parameters, const Eigen::Ref<const Vector>& gradients) {
  ++step_count_;
  const Scalar beta1 = static_cast<Scalar>(config_.beta1);
  const Scalar beta2 = static_cast<Scalar>(config_.beta2);
  const double t = static_cast<double>(step_count_);
  const double bias_correction1 = 1.0 - std::pow(config_.beta1, t);
  const double bias_correction2 = 1.0 - std::pow(config_.beta2, t);
  const Scalar step_size = static_cast<Scalar>(config_.learning_rate / bias_correction1);
  const Scalar inverse_sqrt_correction2 = static_cast<Scalar>(1.0 / std::sqrt(bias_correction2));
  const Scalar epsilon = static_cast<Scalar>(config_.epsilon);

  // element-wise, in segments spread over the product pool (each element is independent, so
  // the result does not depend on the split)
  const Scalar decay = static_cast<Scalar>(config_.weight_decay);
  const Eigen::Index size = parameters.size();
  constexpr Eigen::Index kSegment = 1 << 15;
  product_pool().parallel_for(static_cast<int>((size + kSegment - 1) / kSegment), [&](int segment) {
    const Eigen::Index start = segment * kSegment, length = std::min(kSegment, size - start);
    auto work = work_.segment(start, length);
    auto first = first_moment_.segment(start, length);
    auto second = second_moment_.segment(start, length);
    auto values = parameters.segment(start, length);
    // effective gradient (with torch's coupled L2 weight decay)
    if (decay != Scalar(0))
      work = gradients.segment(start, length) + decay * values;
    else
      work = gradients.segment(start, length);
    first = beta1 * first + (Scalar(1) - beta1) * work;
    second = beta2 * second + (Scalar(1) - beta2) * work.cwiseAbs2();
    values.array() -=
        step_size * first.array() / (second.array().sqrt() * inverse_sqrt_correction2 + epsilon);
  });
}

template class Adam<float>;
template class Adam<double>;

}  // namespace adr_imitation::core
