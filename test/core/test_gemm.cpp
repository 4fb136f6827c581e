// The float products behind the networks (core/gemm.h): every kernel the CPU runs against a
// double-precision reference on edge shapes (tile and block remainders, both transposes,
// accumulation, strides wider than the rows), the same bits for any split of the rows or
// columns, the AVX2 and AVX-512 kernels giving the same bits, and the fused epilogue (bias,
// ReLU, mask) giving the bits of applying it afterwards.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <random>
#include <vector>

#include "adr_imitation/core/gemm.h"

namespace adr_imitation::core {
namespace {

// A column-major matrix with a column stride wider than its rows (a block of a bigger one).
struct Stored {
  long rows = 0, columns = 0, stride = 0;
  std::vector<float> values;
  Stored(long rows_, long columns_, std::mt19937& rng)
      : rows(rows_), columns(columns_), stride(rows_ + 3), values(stride * columns_) {
    std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
    for (float& value : values)
      value = uniform(rng);
  }
  float at(long row, long column) const { return values[row + column * stride]; }
};

// op(x)(i, j)
float element(const Stored& x, bool transposed, long i, long j) {
  return transposed ? x.at(j, i) : x.at(i, j);
}

std::vector<GemmKernel> supported_kernels() {
  std::vector<GemmKernel> kernels;
  for (GemmKernel kernel : {GemmKernel::kEigen, GemmKernel::kAvx2, GemmKernel::kAvx512}) {
    if (gemm_kernel_supported(kernel))
      kernels.push_back(kernel);
  }
  return kernels;
}

// Restores the process's kernel when a test ends.
class GemmTest : public ::testing::Test {
 protected:
  void TearDown() override { set_gemm_kernel(initial_); }
  const GemmKernel initial_ = gemm_kernel();
};

struct Shape {
  long m, n, k;
};
// tile remainders (MR 16 / 32, NR 6 / 12), depth blocks (256), row blocks (192), tiny shapes
const Shape kShapes[] = {{1, 5, 9},     {7, 13, 40},   {8, 4, 8},     {33, 13, 257},
                         {200, 25, 31}, {64, 64, 256}, {193, 7, 600}, {31, 50, 1},
                         {3, 2, 5},     {9, 7, 0},     {750, 37, 20}, {45, 260, 513}};

// c = / += op(a) op(b) for one kernel, checked element by element against double sums
void check_kernel(GemmKernel kernel, bool transpose_a, bool transpose_b, bool accumulate) {
  std::mt19937 rng(7);
  for (const Shape& shape : kShapes) {
    const Stored a = transpose_a ? Stored(shape.k, shape.m, rng) : Stored(shape.m, shape.k, rng);
    const Stored b = transpose_b ? Stored(shape.n, shape.k, rng) : Stored(shape.k, shape.n, rng);
    Stored c(shape.m, shape.n, rng);
    const std::vector<float> before = c.values;
    gemm(shape.m, shape.n, shape.k, GemmOperand<float>{a.values.data(), a.stride, transpose_a},
         GemmOperand<float>{b.values.data(), b.stride, transpose_b}, c.values.data(), c.stride,
         accumulate);
    for (long j = 0; j < shape.n; ++j) {
      for (long i = 0; i < shape.m; ++i) {
        double sum = accumulate ? before[i + j * c.stride] : 0.0, magnitude = std::fabs(sum);
        for (long p = 0; p < shape.k; ++p) {
          const double term =
              static_cast<double>(element(a, transpose_a, i, p)) * element(b, transpose_b, p, j);
          sum += term;
          magnitude += std::fabs(term);
        }
        ASSERT_NEAR(c.at(i, j), sum, 1e-6 * (magnitude + 1.0))
            << gemm_kernel_name(kernel) << " m " << shape.m << " n " << shape.n << " k " << shape.k
            << " at (" << i << ", " << j << ") transposes " << transpose_a << transpose_b
            << " accumulate " << accumulate;
      }
      // the padding between columns is never written
      for (long i = shape.m; i < c.stride; ++i)
        ASSERT_EQ(c.values[i + j * c.stride], before[i + j * c.stride]);
    }
  }
}

TEST_F(GemmTest, EveryKernelMatchesADoublePrecisionReference) {
  for (GemmKernel kernel : supported_kernels()) {
    ASSERT_TRUE(set_gemm_kernel(kernel));
    for (bool transpose_a : {false, true}) {
      for (bool transpose_b : {false, true}) {
        for (bool accumulate : {false, true})
          check_kernel(kernel, transpose_a, transpose_b, accumulate);
      }
    }
  }
}

TEST_F(GemmTest, TheWidestSupportedKernelIsTheDefault) {
  // ctest runs this without ADR_GEMM_KERNEL
  const GemmKernel expected = gemm_kernel_supported(GemmKernel::kAvx512) ? GemmKernel::kAvx512
                              : gemm_kernel_supported(GemmKernel::kAvx2) ? GemmKernel::kAvx2
                                                                         : GemmKernel::kEigen;
  EXPECT_EQ(initial_, expected);
  EXPECT_STREQ(gemm_kernel_name(GemmKernel::kAvx512), "avx512");
}

// c computed in one call and in pieces (rows split at 16 and 40, columns at 5): the same bits
TEST_F(GemmTest, BlockedKernelsGiveTheSameBitsForAnySplit) {
  std::mt19937 rng(11);
  const long m = 100, n = 30, k = 700;
  const Stored a(m, k, rng), b(n, k, rng);  // c = a * b^T, as the weight gradient
  for (GemmKernel kernel : supported_kernels()) {
    if (kernel == GemmKernel::kEigen)
      continue;
    ASSERT_TRUE(set_gemm_kernel(kernel));
    std::vector<float> whole(m * n), pieces(m * n);
    gemm(m, n, k, {a.values.data(), a.stride, false}, {b.values.data(), b.stride, true},
         whole.data(), m, false);
    const long row_cuts[] = {0, 16, 40, m}, column_cuts[] = {0, 5, n};
    for (int r = 0; r < 3; ++r) {
      for (int s = 0; s < 2; ++s) {
        const long row0 = row_cuts[r], column0 = column_cuts[s];
        gemm(row_cuts[r + 1] - row0, column_cuts[s + 1] - column0, k,
             {a.values.data() + row0, a.stride, false}, {b.values.data() + column0, b.stride, true},
             pieces.data() + row0 + column0 * m, m, false);
      }
    }
    for (long index = 0; index < m * n; ++index)
      ASSERT_EQ(whole[index], pieces[index]) << gemm_kernel_name(kernel) << " element " << index;
  }
}

TEST_F(GemmTest, Avx2AndAvx512GiveTheSameBits) {
  if (!gemm_kernel_supported(GemmKernel::kAvx512) || !gemm_kernel_supported(GemmKernel::kAvx2))
    GTEST_SKIP() << "this CPU lacks AVX-512F or AVX2";
  std::mt19937 rng(13);
  for (const Shape& shape : kShapes) {
    const Stored a(shape.k, shape.m, rng), b(shape.k, shape.n, rng);  // c = a^T b
    std::vector<float> results[2];
    int index = 0;
    for (GemmKernel kernel : {GemmKernel::kAvx2, GemmKernel::kAvx512}) {
      ASSERT_TRUE(set_gemm_kernel(kernel));
      results[index].assign(shape.m * shape.n, 0.5f);
      gemm(shape.m, shape.n, shape.k, {a.values.data(), a.stride, true},
           {b.values.data(), b.stride, false}, results[index].data(), shape.m, true);
      ++index;
    }
    for (std::size_t i = 0; i < results[0].size(); ++i)
      ASSERT_EQ(results[0][i], results[1][i])
          << "m " << shape.m << " n " << shape.n << " k " << shape.k << " element " << i;
  }
}

// the product then, element by element: + bias, ReLU, mask (GemmEpilogue's semantics)
float epilogue_of(float value, float bias, bool relu, float mask) {
  value = value + bias;
  if (relu)
    value = value < 0.0f ? 0.0f : value;
  return mask > 0.0f ? value : 0.0f;
}

// fused into the product or applied afterwards: the same bits, edge tiles and several depth
// blocks included; ReLU keeps a NaN and a NaN mask zeroes (blocked kernels)
TEST_F(GemmTest, TheFusedEpilogueEqualsApplyingItAfterwards) {
  std::mt19937 rng(17);
  const long m = 70, n = 29, k = 300;
  Stored a(m, k, rng), b(k, n, rng), mask(m, n, rng);
  std::vector<float> bias(m);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  for (float& value : bias)
    value = uniform(rng);
  mask.values[5] = 0.0f;
  mask.values[6] = -0.0f;
  for (GemmKernel kernel : supported_kernels()) {
    ASSERT_TRUE(set_gemm_kernel(kernel));
    const bool blocked = kernel != GemmKernel::kEigen;
    if (blocked) {  // a NaN in row 3 of the product and in the mask's element (4, 2)
      a.values[3] = std::nanf("");
      mask.values[4 + 2 * mask.stride] = std::nanf("");
    }
    std::vector<float> plain(m * n), fused(m * n);
    const GemmOperand<float> lhs{a.values.data(), a.stride, false};
    const GemmOperand<float> rhs{b.values.data(), b.stride, false};
    gemm(m, n, k, lhs, rhs, plain.data(), m, false);
    GemmEpilogue<float> epilogue;
    epilogue.row_bias = bias.data();
    epilogue.relu = true;
    epilogue.mask = mask.values.data();
    epilogue.mask_stride = mask.stride;
    gemm(m, n, k, lhs, rhs, fused.data(), m, false, epilogue);
    for (long j = 0; j < n; ++j) {
      for (long i = 0; i < m; ++i) {
        const float expected = epilogue_of(plain[i + j * m], bias[i], true, mask.at(i, j));
        const float got = fused[i + j * m];
        ASSERT_TRUE(std::isnan(expected) ? std::isnan(got) : got == expected)
            << gemm_kernel_name(kernel) << " (" << i << ", " << j << "): " << got << " vs "
            << expected;
      }
    }
    if (blocked) {
      EXPECT_EQ(fused[4 + 2 * m], 0.0f);  // NaN mask
      bool nan_kept = false;
      for (long j = 0; j < n; ++j)
        nan_kept = nan_kept || (mask.at(3, j) > 0.0f && std::isnan(fused[3 + j * m]));
      EXPECT_TRUE(nan_kept) << "ReLU must keep a NaN";
      a.values[3] = 0.5f;
      mask.values[4 + 2 * mask.stride] = 1.0f;
    }
  }
}

TEST_F(GemmTest, DoublePrecisionIsEigensProduct) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(20, 30), b = Eigen::MatrixXd::Random(30, 10);
  Eigen::MatrixXd c = Eigen::MatrixXd::Ones(20, 10);
  gemm(20, 10, 30, GemmOperand<double>{a.data(), 20, false},
       GemmOperand<double>{b.data(), 30, false}, c.data(), 20, true);
  EXPECT_LT((c - (Eigen::MatrixXd::Ones(20, 10) + a * b)).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace adr_imitation::core
