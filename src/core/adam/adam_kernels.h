// Adam's element-wise float update, one copy per ISA (each in a translation unit compiled for
// that ISA, with contraction off, so that every copy rounds each operation alike and gives the
// same bits). Call an ISA's copy only when gemm_kernel_supported says the CPU runs it.
#pragma once

namespace adr_imitation::core::adam_detail {

/// The step's constants, as the update uses them.
struct AdamCoefficients {
  float beta1 = 0.0f;
  float one_minus_beta1 = 0.0f;
  float beta2 = 0.0f;
  float one_minus_beta2 = 0.0f;
  float step_size = 0.0f;                 ///< lr / (1 - beta1^t)
  float inverse_sqrt_correction2 = 0.0f;  ///< 1 / sqrt(1 - beta2^t)
  float epsilon = 0.0f;
  float weight_decay = 0.0f;
};

/// One pass over `length` elements: g = gradient (+ decay * value), m and v updated in place,
/// value -= step_size * m / (sqrt(v) * inverse_sqrt_correction2 + epsilon).
void adam_update_baseline(const AdamCoefficients& coefficients, float* values,
                          const float* gradients, float* first, float* second, long length);
void adam_update_avx2(const AdamCoefficients& coefficients, float* values, const float* gradients,
                      float* first, float* second, long length);
void adam_update_avx512(const AdamCoefficients& coefficients, float* values, const float* gradients,
                        float* first, float* second, long length);

}  // namespace adr_imitation::core::adam_detail
