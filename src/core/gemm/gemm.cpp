#include "adr_imitation/core/gemm.h"

#include <Eigen/Core>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "gemm_kernels.h"

namespace adr_imitation::core {

namespace {

GemmKernel widest_supported() {
  if (gemm_kernel_supported(GemmKernel::kAvx512))
    return GemmKernel::kAvx512;
  if (gemm_kernel_supported(GemmKernel::kAvx2))
    return GemmKernel::kAvx2;
  return GemmKernel::kEigen;
}

// the automatic choice, or ADR_GEMM_KERNEL's when the CPU runs it
GemmKernel initial_kernel() {
  const GemmKernel automatic = widest_supported();
  const char* requested = std::getenv("ADR_GEMM_KERNEL");
  if (requested == nullptr || *requested == '\0')
    return automatic;
  for (GemmKernel kernel : {GemmKernel::kEigen, GemmKernel::kAvx2, GemmKernel::kAvx512}) {
    if (std::strcmp(requested, gemm_kernel_name(kernel)) != 0)
      continue;
    if (gemm_kernel_supported(kernel))
      return kernel;
    std::fprintf(stderr, "ADR_GEMM_KERNEL=%s: this CPU cannot run it; using %s\n", requested,
                 gemm_kernel_name(automatic));
    return automatic;
  }
  std::fprintf(stderr, "ADR_GEMM_KERNEL=%s: unknown (eigen, avx2 or avx512); using %s\n", requested,
               gemm_kernel_name(automatic));
  return automatic;
}

std::atomic<GemmKernel>& current_kernel() {
  static std::atomic<GemmKernel> kernel{initial_kernel()};
  return kernel;
}

// op(x) of an operand whose op(x) is rows x columns
template <typename Scalar, typename Body>
void with_operand(const GemmOperand<Scalar>& x, long rows, long columns, Body&& body) {
  using ConstMap = Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>, 0,
                              Eigen::OuterStride<>>;
  if (x.transposed) {
    body(ConstMap(x.data, columns, rows, Eigen::OuterStride<>(x.stride)).transpose());
  } else {
    body(ConstMap(x.data, rows, columns, Eigen::OuterStride<>(x.stride)));
  }
}

template <typename Scalar>
void eigen_gemm(long m, long n, long k, const GemmOperand<Scalar>& a, const GemmOperand<Scalar>& b,
                Scalar* c, long ldc, bool accumulate, const GemmEpilogue<Scalar>& epilogue) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Eigen::Map<Matrix, 0, Eigen::OuterStride<>> out(c, m, n, Eigen::OuterStride<>(ldc));
  with_operand(a, m, k, [&](const auto& lhs) {
    with_operand(b, k, n, [&](const auto& rhs) {
      if (accumulate) {
        out.noalias() += lhs * rhs;
      } else {
        out.noalias() = lhs * rhs;
      }
    });
  });
  // the epilogue as separate passes
  if (epilogue.row_bias != nullptr)
    out.colwise() +=
        Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>(epilogue.row_bias, m);
  if (epilogue.relu)
    out = out.cwiseMax(Scalar(0));
  if (epilogue.mask != nullptr) {
    const Eigen::Map<const Matrix, 0, Eigen::OuterStride<>> mask(
        epilogue.mask, m, n, Eigen::OuterStride<>(epilogue.mask_stride));
    out = (mask.array() > Scalar(0)).select(out, Scalar(0));
  }
}

}  // namespace

const char* gemm_kernel_name(GemmKernel kernel) {
  switch (kernel) {
    case GemmKernel::kEigen:
      return "eigen";
    case GemmKernel::kAvx2:
      return "avx2";
    case GemmKernel::kAvx512:
      return "avx512";
  }
  return "eigen";
}

bool gemm_kernel_supported(GemmKernel kernel) {
  switch (kernel) {
    case GemmKernel::kEigen:
      return true;
    case GemmKernel::kAvx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case GemmKernel::kAvx512:
      return __builtin_cpu_supports("avx512f");
  }
  return false;
}

GemmKernel gemm_kernel() {
  return current_kernel().load(std::memory_order_relaxed);
}

bool set_gemm_kernel(GemmKernel kernel) {
  if (!gemm_kernel_supported(kernel))
    return false;
  current_kernel().store(kernel, std::memory_order_relaxed);
  return true;
}

void gemm(long m, long n, long k, const GemmOperand<float>& a, const GemmOperand<float>& b,
          float* c, long ldc, bool accumulate, const GemmEpilogue<float>& epilogue) {
  if (m <= 0 || n <= 0)
    return;
  const GemmKernel kernel = gemm_kernel();
  // every shape through the chosen kernel: a row chunk of a multithreaded product may be
  // small, and its bits must not depend on the cut
  if (kernel == GemmKernel::kEigen || k <= 0) {
    eigen_gemm(m, n, k, a, b, c, ldc, accumulate, epilogue);
  } else if (kernel == GemmKernel::kAvx512) {
    gemm_detail::gemm_avx512(m, n, k, a, b, c, ldc, accumulate, epilogue);
  } else {
    gemm_detail::gemm_avx2(m, n, k, a, b, c, ldc, accumulate, epilogue);
  }
}

void gemm(long m, long n, long k, const GemmOperand<double>& a, const GemmOperand<double>& b,
          double* c, long ldc, bool accumulate, const GemmEpilogue<double>& epilogue) {
  if (m > 0 && n > 0)
    eigen_gemm(m, n, k, a, b, c, ldc, accumulate, epilogue);
}

}  // namespace adr_imitation::core
