#include "adr_imitation/core/adam.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "adam/adam_kernels.h"
#include "adr_imitation/core/gemm.h"
#include "adr_imitation/core/thread_pool.h"

namespace adr_imitation::core {

double cosine_learning_rate(double base, std::int64_t step, std::int64_t steps) {
  const double progress = static_cast<double>(step - 1) / static_cast<double>(steps);
  return base * 0.5 * (1.0 + std::cos(3.14159265358979323846 * progress));
}

template <typename Scalar>
Adam<Scalar>::Adam(Eigen::Index size, AdamConfig config)
    : config_(config), first_moment_(Vector::Zero(size)), second_moment_(Vector::Zero(size)) {}

namespace {

constexpr Eigen::Index kSegment = 1 << 15;

// the float update of the ISA the products use (the same bits for each)
void update_segment(const adam_detail::AdamCoefficients& coefficients, float* values,
                    const float* gradients, float* first, float* second, long length) {
  switch (gemm_kernel()) {
    case GemmKernel::kAvx512:
      adam_detail::adam_update_avx512(coefficients, values, gradients, first, second, length);
      break;
    case GemmKernel::kAvx2:
      adam_detail::adam_update_avx2(coefficients, values, gradients, first, second, length);
      break;
    default:
      adam_detail::adam_update_baseline(coefficients, values, gradients, first, second, length);
  }
}

// double: the same operations in the same order, unvectorised (tests and checks only)
void update_segment(const AdamConfig& config, double step_size, double inverse_sqrt_correction2,
                    double* values, const double* gradients, double* first, double* second,
                    long length) {
  for (long i = 0; i < length; ++i) {
    const double gradient = gradients[i] + config.weight_decay * values[i];
    first[i] = config.beta1 * first[i] + (1.0 - config.beta1) * gradient;
    second[i] = config.beta2 * second[i] + (1.0 - config.beta2) * (gradient * gradient);
    values[i] -=
        step_size * first[i] / (std::sqrt(second[i]) * inverse_sqrt_correction2 + config.epsilon);
  }
}

}  // namespace

template <typename Scalar>
void Adam<Scalar>::step(Eigen::Ref<Vector> parameters, const Eigen::Ref<const Vector>& gradients) {
  ++step_count_;
  const double t = static_cast<double>(step_count_);
  const double bias_correction1 = 1.0 - std::pow(config_.beta1, t);
  const double bias_correction2 = 1.0 - std::pow(config_.beta2, t);
  const double step_size = config_.learning_rate / bias_correction1;
  const double inverse_sqrt_correction2 = 1.0 / std::sqrt(bias_correction2);

  // element-wise, in segments spread over the product pool (each element is independent, so
  // the result does not depend on the split); one fused pass per segment
  const Eigen::Index size = parameters.size();
  product_pool().parallel_for(static_cast<int>((size + kSegment - 1) / kSegment), [&](int segment) {
    const Eigen::Index start = segment * kSegment, length = std::min(kSegment, size - start);
    if constexpr (std::is_same_v<Scalar, float>) {
      adam_detail::AdamCoefficients coefficients;
      coefficients.beta1 = static_cast<float>(config_.beta1);
      coefficients.one_minus_beta1 = 1.0f - coefficients.beta1;
      coefficients.beta2 = static_cast<float>(config_.beta2);
      coefficients.one_minus_beta2 = 1.0f - coefficients.beta2;
      coefficients.step_size = static_cast<float>(step_size);
      coefficients.inverse_sqrt_correction2 = static_cast<float>(inverse_sqrt_correction2);
      coefficients.epsilon = static_cast<float>(config_.epsilon);
      coefficients.weight_decay = static_cast<float>(config_.weight_decay);
      update_segment(coefficients, parameters.data() + start, gradients.data() + start,
                     first_moment_.data() + start, second_moment_.data() + start, length);
    } else {
      update_segment(config_, step_size, inverse_sqrt_correction2, parameters.data() + start,
                     gradients.data() + start, first_moment_.data() + start,
                     second_moment_.data() + start, length);
    }
  });
}

template class Adam<float>;
template class Adam<double>;

}  // namespace adr_imitation::core
