// The ISA-specific products behind core::gemm (each in a translation unit compiled for its
// ISA; call only when gemm_kernel_supported says the CPU runs it).
#pragma once

#include "adr_imitation/core/gemm.h"

namespace adr_imitation::core::gemm_detail {

void gemm_avx2(long m, long n, long k, const GemmOperand<float>& a, const GemmOperand<float>& b,
               float* c, long ldc, bool accumulate, const GemmEpilogue<float>& epilogue);
void gemm_avx512(long m, long n, long k, const GemmOperand<float>& a, const GemmOperand<float>& b,
                 float* c, long ldc, bool accumulate, const GemmEpilogue<float>& epilogue);

}  // namespace adr_imitation::core::gemm_detail
