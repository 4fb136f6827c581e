// Single-precision matrix products for the networks' batched layers, with kernels chosen at
// run time from the CPU. The default build is compiled for baseline x86-64 (SSE2), where
// Eigen's own product runs at a third of what the same CPU does with AVX2 or AVX-512; these
// kernels carry their own vector code, so a portable binary still trains at the speed of the
// machine it runs on. Column-major storage, like Eigen's default.
#pragma once

namespace adr_imitation::core {

/// The implementation of the float products.
enum class GemmKernel {
  kEigen,   ///< Eigen's product as this build was compiled (any CPU)
  kAvx2,    ///< blocked kernel with AVX2 and FMA (16 x 6 register tile)
  kAvx512,  ///< blocked kernel with AVX-512F (32 x 12 register tile)
};

/// "eigen", "avx2" or "avx512".
const char* gemm_kernel_name(GemmKernel kernel);

/// True when this CPU can run `kernel` (kEigen always).
bool gemm_kernel_supported(GemmKernel kernel);

/// The kernel in use. Chosen on first use: the widest the CPU supports (AVX-512F, else AVX2
/// with FMA, else Eigen). The environment variable ADR_GEMM_KERNEL=eigen|avx2|avx512 asks for
/// one; an unknown name or a kernel the CPU lacks is reported on stderr and the automatic
/// choice is kept.
GemmKernel gemm_kernel();

/// Uses `kernel` from now on (tests and benchmarks; not while products run in other threads).
/// False, and nothing changed, when the CPU cannot run it.
bool set_gemm_kernel(GemmKernel kernel);

/// A column-major operand as the product reads it: op(X) is X or its transpose, and element
/// (i, j) of X is data[i + j * stride].
template <typename Scalar>
struct GemmOperand {
  const Scalar* data;
  long stride;
  bool transposed;
};

/// Element-wise work done on each element of c once its sum is complete, in this order (fused
/// into the product, so c is written once): add the row's bias, apply ReLU, then keep the value
/// only where a mask is positive (ReLU's derivative expressed through its output). ReLU is
/// max(0, x) with NaN kept, the mask's test is mask > 0 (NaN false), as Eigen's cwiseMax(0) and
/// (mask > 0).select(x, 0) do.
template <typename Scalar>
struct GemmEpilogue {
  const Scalar* row_bias = nullptr;  ///< c(i, j) += row_bias[i]
  bool relu = false;                 ///< c(i, j) = max(0, c(i, j))
  const Scalar* mask = nullptr;      ///< c(i, j) = mask(i, j) > 0 ? c(i, j) : 0
  long mask_stride = 0;              ///< mask(i, j) = mask[i + j * mask_stride]
};

/// c = op(a) * op(b), or c += op(a) * op(b) with `accumulate`; op(a) is m x k, op(b) k x n and
/// c (m x n) has column stride ldc and must not overlap the operands.
///
/// With the AVX2 and AVX-512 kernels every element is summed over k in one fixed order that
/// depends on k alone: blocks of 256 terms, each summed from zero in order with fused
/// multiply-adds, then added to c. Results therefore do not depend on how a caller splits m or
/// n over threads, and the two kernels give the same bits.
/// Then `epilogue` is applied to every element (the same bits as applying it afterwards).
void gemm(long m, long n, long k, const GemmOperand<float>& a, const GemmOperand<float>& b,
          float* c, long ldc, bool accumulate, const GemmEpilogue<float>& epilogue = {});

/// The same product in double precision (the networks' gradient checks): Eigen's, always.
void gemm(long m, long n, long k, const GemmOperand<double>& a, const GemmOperand<double>& b,
          double* c, long ldc, bool accumulate, const GemmEpilogue<double>& epilogue = {});

}  // namespace adr_imitation::core
