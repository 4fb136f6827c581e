// The blocked product with AVX2 registers (16 x 6 tile: 12 accumulators). This file is
// compiled with -mavx2 -mfma; only gemm_avx2 leaves it, and it runs only after the CPU
// was checked (gemm.cpp).
#include <immintrin.h>

#include <cstdlib>

#include "gemm_kernels.h"

namespace adr_imitation::core::gemm_detail {

namespace {

struct V {
  using Reg = __m256;
  static constexpr long kWidth = 8;
  static constexpr long kColumns = 6;
  static Reg zero() { return _mm256_setzero_ps(); }
  static Reg load(const float* x) { return _mm256_load_ps(x); }
  static Reg load_unaligned(const float* x) { return _mm256_loadu_ps(x); }
  static void store_unaligned(float* x, Reg value) { _mm256_storeu_ps(x, value); }
  static Reg broadcast(const float* x) { return _mm256_set1_ps(*x); }
  static Reg fma(Reg a, Reg b, Reg c) { return _mm256_fmadd_ps(a, b, c); }
  static Reg add(Reg a, Reg b) { return _mm256_add_ps(a, b); }
  // max(0, x) keeping NaN (MAXPS returns its second operand when one is NaN)
  static Reg relu(Reg x) { return _mm256_max_ps(_mm256_setzero_ps(), x); }
  // x where mask > 0 (ordered: NaN is false), else +0
  static Reg where_positive(Reg mask, Reg x) {
    return _mm256_and_ps(_mm256_cmp_ps(mask, _mm256_setzero_ps(), _CMP_GT_OQ), x);
  }
};

#include "blocked_gemm.inc"

}  // namespace

void gemm_avx2(long m, long n, long k, const GemmOperand<float>& a, const GemmOperand<float>& b,
               float* c, long ldc, bool accumulate, const GemmEpilogue<float>& epilogue) {
  blocked_gemm(m, n, k, a, b, c, ldc, accumulate, epilogue);
}

}  // namespace adr_imitation::core::gemm_detail
