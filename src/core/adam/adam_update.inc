// The body of each ISA's Adam update (adam_kernels.h): a plain loop that the compiler
// vectorises for the including file's ISA. Define ADR_ADAM_UPDATE before including it.
#include <cmath>

#include "adam_kernels.h"

namespace adr_imitation::core::adam_detail {

namespace {

// one fused pass: every array is read once and written once (the separate Eigen expressions
// it replaces made a pass per expression); `Decay` hoists the weight-decay branch
template <bool Decay>
void update(const AdamCoefficients& c, float* __restrict values, const float* __restrict gradients,
            float* __restrict first, float* __restrict second, long length) {
  for (long i = 0; i < length; ++i) {
    float gradient = gradients[i];
    if (Decay)
      gradient = gradient + c.weight_decay * values[i];
    const float m = c.beta1 * first[i] + c.one_minus_beta1 * gradient;
    const float v = c.beta2 * second[i] + c.one_minus_beta2 * (gradient * gradient);
    first[i] = m;
    second[i] = v;
    values[i] =
        values[i] - (c.step_size * m) / (std::sqrt(v) * c.inverse_sqrt_correction2 + c.epsilon);
  }
}

}  // namespace

void ADR_ADAM_UPDATE(const AdamCoefficients& coefficients, float* values, const float* gradients,
                     float* first, float* second, long length) {
  if (coefficients.weight_decay != 0.0f)
    update<true>(coefficients, values, gradients, first, second, length);
  else
    update<false>(coefficients, values, gradients, first, second, length);
}

}  // namespace adr_imitation::core::adam_detail
