// The blocked product with AVX-512F registers (32 x 12 tile: 24 accumulators). This file is
// compiled with -mavx512f -mfma; only gemm_avx512 leaves it, and it runs only after the CPU
// was checked (gemm.cpp).
#include <immintrin.h>

#include <cstdlib>

#include "gemm_kernels.h"

namespace adr_imitation::core::gemm_detail {

namespace {

struct V {
  using Reg = __m512;
  static constexpr long kWidth = 16;
  static constexpr long kColumns = 12;
  static Reg zero() { return _mm512_setzero_ps(); }
  static Reg load(const float* x) { return _mm512_load_ps(x); }
  static Reg load_unaligned(const float* x) { return _mm512_loadu_ps(x); }
  static void store_unaligned(float* x, Reg value) { _mm512_storeu_ps(x, value); }
  static Reg broadcast(const float* x) { return _mm512_set1_ps(*x); }
  static Reg fma(Reg a, Reg b, Reg c) { return _mm512_fmadd_ps(a, b, c); }
  static Reg add(Reg a, Reg b) { return _mm512_add_ps(a, b); }
  // max(0, x) keeping NaN (MAXPS returns its second operand when one is NaN)
  static Reg relu(Reg x) { return _mm512_max_ps(_mm512_setzero_ps(), x); }
  // x where mask > 0 (ordered: NaN is false), else +0
  static Reg where_positive(Reg mask, Reg x) {
    return _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(mask, _mm512_setzero_ps(), _CMP_GT_OQ), x);
  }
};

#include "blocked_gemm.inc"

}  // namespace

void gemm_avx512(long m, long n, long k, const GemmOperand<float>& a, const GemmOperand<float>& b,
                 float* c, long ldc, bool accumulate, const GemmEpilogue<float>& epilogue) {
  blocked_gemm(m, n, k, a, b, c, ldc, accumulate, epilogue);
}

}  // namespace adr_imitation::core::gemm_detail
