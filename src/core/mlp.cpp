#include "adr_imitation/core/mlp.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

#include "adr_imitation/core/gemm.h"
#include "adr_imitation/core/thread_pool.h"

namespace adr_imitation::core {

namespace {

// With several threads, every batched product is cut into (at most) four chunks of the rows of
// the weight-shaped operand, so that each chunk packs its own part of the weights and only the
// batch-sized operand is read again per chunk. The product pool spreads the chunks over its
// threads; more chunks than threads let a thread that was held up (by a wake-up, or another
// process) do less (two chunks for two threads were 10-20 % slower in one pair of runs; a
// later run put the difference inside this machine's drift).
// A product with fewer rows than a chunk's minimum (the output layers, the decoder's input
// gradient) is cut into chunks of its columns instead: as one chunk it ran on one thread while
// the others waited, about a twentieth of a VAE step at two threads.
// With one thread a product is not cut at all. With the AVX2 / AVX-512 kernels an element's sum
// does not depend on the cut (core/gemm.h), so every thread count gives the same bits; with Eigen's
// product the chunk boundaries, which depend on the shapes only, make the results the same for
// any number of threads >= 2.
constexpr Eigen::Index kMaxChunks = 4, kMinChunkRows = 64, kRowAlignment = 16;
// columns of a column chunk: whole register tiles of both kernels (6 and 12 columns)
constexpr Eigen::Index kMinChunkColumns = 48, kColumnAlignment = 12;

Eigen::Index chunk_size(Eigen::Index count, Eigen::Index minimum, Eigen::Index alignment) {
  const Eigen::Index quarter = (count + kMaxChunks - 1) / kMaxChunks;
  const Eigen::Index aligned = (quarter + alignment - 1) / alignment * alignment;
  return std::max(minimum, aligned);
}

// Calls body(row_start, height, column_start, width) for the chunks of a product with `rows` x
// `columns` outputs: one call for everything with one thread, else row chunks (column chunks
// when there are fewer rows than a row chunk's minimum) spread over the pool. Every row of the
// product lies in exactly one chunk whose column_start is 0.
template <typename Body>
void for_product_chunks(Eigen::Index rows, Eigen::Index columns, Body&& body) {
  if (product_pool().threads() == 1 || rows == 0 || columns == 0) {
    body(Eigen::Index{0}, rows, Eigen::Index{0}, columns);
    return;
  }
  if (rows < kMinChunkRows) {
    const Eigen::Index step = chunk_size(columns, kMinChunkColumns, kColumnAlignment);
    product_pool().parallel_for(static_cast<int>((columns + step - 1) / step), [&](int chunk) {
      const Eigen::Index start = chunk * step;
      body(Eigen::Index{0}, rows, start, std::min(step, columns - start));
    });
    return;
  }
  const Eigen::Index step = chunk_size(rows, kMinChunkRows, kRowAlignment);
  product_pool().parallel_for(static_cast<int>((rows + step - 1) / step), [&](int chunk) {
    const Eigen::Index start = chunk * step;
    body(start, std::min(step, rows - start), Eigen::Index{0}, columns);
  });
}

// Chunks (rows [start, start + height), columns [column, column + width)) of the products the
// layers compute, through core::gemm (its run-time chosen kernels for float, Eigen for double).
// Matrices are column-major with their row count as column stride.

// out[rows, columns] = W[rows] * x[:, columns] + b[rows], with ReLU fused when `relu`
template <typename Scalar, typename Out, typename Weights, typename Input>
void weight_rows_times(Out& out, const Weights& weights, const Input& x, const Scalar* biases,
                       bool relu, Eigen::Index start, Eigen::Index height, Eigen::Index column,
                       Eigen::Index width) {
  GemmEpilogue<Scalar> epilogue;
  epilogue.row_bias = biases + start;
  epilogue.relu = relu;
  gemm(height, width, weights.cols(),
       GemmOperand<Scalar>{weights.data() + start, weights.rows(), false},
       GemmOperand<Scalar>{x.data() + column * x.rows(), x.rows(), false},
       out.data() + start + column * out.rows(), out.rows(), false, epilogue);
}

// out[rows, columns] = W^T[rows] * delta[:, columns] (rows of W^T are columns of W), zeroed
// where `mask` (when not null; same shape as out) is not positive
template <typename Scalar, typename Out, typename Weights, typename Delta>
void transposed_weight_rows_times(Out& out, const Weights& weights, const Delta& delta,
                                  const Scalar* mask, Eigen::Index start, Eigen::Index height,
                                  Eigen::Index column, Eigen::Index width) {
  GemmEpilogue<Scalar> epilogue;
  if (mask != nullptr) {
    epilogue.mask = mask + start + column * out.rows();
    epilogue.mask_stride = out.rows();
  }
  gemm(height, width, weights.rows(),
       GemmOperand<Scalar>{weights.data() + start * weights.rows(), weights.rows(), true},
       GemmOperand<Scalar>{delta.data() + column * delta.rows(), delta.rows(), false},
       out.data() + start + column * out.rows(), out.rows(), false, epilogue);
}

// gradient[rows, columns] += delta[rows] * input^T[:, columns] (= with `overwrite`)
template <typename Scalar, typename Gradient, typename Delta, typename Input>
void outer_rows(Gradient& gradient, const Delta& delta, const Input& input, bool overwrite,
                Eigen::Index start, Eigen::Index height, Eigen::Index column, Eigen::Index width) {
  gemm(height, width, delta.cols(), GemmOperand<Scalar>{delta.data() + start, delta.rows(), false},
       GemmOperand<Scalar>{input.data() + column, input.rows(), true},
       gradient.data() + start + column * gradient.rows(), gradient.rows(), !overwrite);
}

// sums[rows] = the sums of delta's rows, each over the columns in order, so that the bits do not
// depend on the rows' chunk (Eigen's rowwise().sum() of a block took another order for some rows
// near a chunk's edge)
template <typename Scalar, typename Delta>
void row_sums(Scalar* sums, const Delta& delta, Eigen::Index start, Eigen::Index height) {
  Scalar* out = sums + start;
  for (Eigen::Index i = 0; i < height; ++i)
    out[i] = Scalar(0);
  for (Eigen::Index j = 0; j < delta.cols(); ++j) {
    const Scalar* column = delta.data() + start + j * delta.rows();
    for (Eigen::Index i = 0; i < height; ++i)
      out[i] += column[i];
  }
}

}  // namespace

Eigen::Index MlpShape::parameter_count() const {
  Eigen::Index count = 0;
  for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
    count += static_cast<Eigen::Index>(sizes[i + 1]) * (sizes[i] + 1);
  }
  return count;
}

bool MlpShape::operator==(const MlpShape& other) const {
  return sizes == other.sizes && hidden == other.hidden && output == other.output &&
         output_scale == other.output_scale;
}

namespace {

// in-place activation of a block
template <typename Derived>
void apply_activation(Activation activation, Eigen::MatrixBase<Derived>& values) {
  switch (activation) {
    case Activation::kIdentity:
      break;
    case Activation::kRelu:
      values = values.cwiseMax(typename Derived::Scalar(0));
      break;
    case Activation::kTanh:
      values = values.array().tanh().matrix();
      break;
  }
}

// delta *= f'(.) expressed through the activation's output y
template <typename Delta, typename Output>
void multiply_by_derivative(Activation activation, Eigen::MatrixBase<Delta>& delta,
                            const Eigen::MatrixBase<Output>& output) {
  using Scalar = typename Delta::Scalar;
  switch (activation) {
    case Activation::kIdentity:
      break;
    case Activation::kRelu:
      delta = (output.array() > Scalar(0)).select(delta, Scalar(0));
      break;
    case Activation::kTanh:
      delta.array() *= (Scalar(1) - output.array().square());
      break;
  }
}

}  // namespace

template <typename Scalar>
Mlp<Scalar>::Mlp(MlpShape shape) : shape_(std::move(shape)) {
  if (shape_.sizes.size() < 2)
    throw std::invalid_argument("Mlp needs at least two layer sizes");
  for (int size : shape_.sizes) {
    if (size <= 0)
      throw std::invalid_argument("Mlp layer sizes must be positive");
  }
  Eigen::Index offset = 0;
  for (int layer = 0; layer < layer_count(); ++layer) {
    offsets_.push_back(offset);
    offset += static_cast<Eigen::Index>(shape_.sizes[layer + 1]) * (shape_.sizes[layer] + 1);
  }
  outputs_.resize(layer_count());
}

template <typename Scalar>
void Mlp<Scalar>::bind(Scalar* parameters, Scalar* gradients) {
  parameters_ = parameters;
  gradients_ = gradients;
}

template <typename Scalar>
void Mlp<Scalar>::initialize(Rng& rng) {
  for (int layer = 0; layer < layer_count(); ++layer) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(shape_.sizes[layer]));
    auto w = weight(layer);
    // row-major draw order, like torch's uniform_ over a (out, in) tensor
    for (Eigen::Index row = 0; row < w.rows(); ++row) {
      for (Eigen::Index col = 0; col < w.cols(); ++col) {
        w(row, col) = static_cast<Scalar>(rng.uniform(-bound, bound));
      }
    }
    auto b = bias(layer);
    for (Eigen::Index i = 0; i < b.size(); ++i)
      b(i) = static_cast<Scalar>(rng.uniform(-bound, bound));
  }
}

template <typename Scalar>
typename Mlp<Scalar>::MatrixMap Mlp<Scalar>::weight(int layer) {
  return MatrixMap(parameters_ + offsets_[layer], shape_.sizes[layer + 1], shape_.sizes[layer]);
}

template <typename Scalar>
typename Mlp<Scalar>::VectorMap Mlp<Scalar>::bias(int layer) {
  return VectorMap(parameters_ + offsets_[layer] +
                       static_cast<Eigen::Index>(shape_.sizes[layer + 1]) * shape_.sizes[layer],
                   shape_.sizes[layer + 1]);
}

template <typename Scalar>
Eigen::Map<const typename Mlp<Scalar>::Matrix> Mlp<Scalar>::weight(int layer) const {
  return Eigen::Map<const Matrix>(parameters_ + offsets_[layer], shape_.sizes[layer + 1],
                                  shape_.sizes[layer]);
}

template <typename Scalar>
Eigen::Map<const typename Mlp<Scalar>::Vector> Mlp<Scalar>::bias(int layer) const {
  return Eigen::Map<const Vector>(
      parameters_ + offsets_[layer] +
          static_cast<Eigen::Index>(shape_.sizes[layer + 1]) * shape_.sizes[layer],
      shape_.sizes[layer + 1]);
}

template <typename Scalar>
typename Mlp<Scalar>::MatrixMap Mlp<Scalar>::weight_gradient(int layer) {
  return MatrixMap(gradients_ + offsets_[layer], shape_.sizes[layer + 1], shape_.sizes[layer]);
}

template <typename Scalar>
typename Mlp<Scalar>::VectorMap Mlp<Scalar>::bias_gradient(int layer) {
  return VectorMap(gradients_ + offsets_[layer] +
                       static_cast<Eigen::Index>(shape_.sizes[layer + 1]) * shape_.sizes[layer],
                   shape_.sizes[layer + 1]);
}

template <typename Scalar>
const typename Mlp<Scalar>::Matrix& Mlp<Scalar>::forward(const Matrix& input) {
  assert(input.rows() == shape_.input_size());
  input_ = &input;
  const Matrix* current = &input;
  for (int layer = 0; layer < layer_count(); ++layer) {
    Matrix& out = outputs_[layer];
    out.resize(shape_.sizes[layer + 1], input.cols());
    const Activation activation = layer + 1 == layer_count() ? shape_.output : shape_.hidden;
    const auto weights = weight(layer);
    const auto biases = bias(layer);
    // the bias and ReLU fused into the product (c is written once); tanh after it, inside the
    // same row chunk, on rows still in cache (element-wise: the values do not depend on the
    // chunks)
    const bool relu = activation == Activation::kRelu;
    for_product_chunks(
        weights.rows(), input.cols(),
        [&](Eigen::Index start, Eigen::Index height, Eigen::Index column, Eigen::Index width) {
          weight_rows_times<Scalar>(out, weights, *current, biases.data(), relu, start, height,
                                    column, width);
          if (!relu) {
            auto chunk = out.block(start, column, height, width);
            apply_activation(activation, chunk);
          }
        });
    current = &out;
  }
  if (shape_.output_scale == 1.0)
    return outputs_.back();
  scaled_output_ = outputs_.back() * static_cast<Scalar>(shape_.output_scale);
  return scaled_output_;
}

template <typename Scalar>
void Mlp<Scalar>::backward(const Matrix& output_gradient, Matrix* input_gradient,
                           GradientStore store) {
  assert(input_ != nullptr && gradients_ != nullptr);
  const int last = layer_count() - 1;
  delta_ = output_gradient;
  if (shape_.output_scale != 1.0)
    delta_ *= static_cast<Scalar>(shape_.output_scale);
  multiply_by_derivative(shape_.output, delta_, outputs_[last]);
  for (int layer = last; layer >= 0; --layer) {
    const Matrix& layer_input = layer == 0 ? *input_ : outputs_[layer - 1];
    MatrixMap weight_grad = weight_gradient(layer);
    auto bias_grad = bias_gradient(layer);
    // the bias gradient of each chunk's rows by the chunk that starts at column 0 (the other
    // chunks of a product cut by columns hold the same rows); a row's sum runs over the batch
    // in the same order whatever the chunk
    const bool overwrite = store == GradientStore::kOverwrite;
    bias_sums_.resize(delta_.rows());
    for_product_chunks(
        delta_.rows(), layer_input.rows(),
        [&](Eigen::Index start, Eigen::Index height, Eigen::Index column, Eigen::Index width) {
          outer_rows<Scalar>(weight_grad, delta_, layer_input, overwrite, start, height, column,
                             width);
          if (column != 0)
            return;
          row_sums(bias_sums_.data(), delta_, start, height);
          if (overwrite)
            bias_grad.segment(start, height) = bias_sums_.segment(start, height);
          else
            bias_grad.segment(start, height) += bias_sums_.segment(start, height);
        });
    if (layer == 0) {
      if (input_gradient != nullptr) {
        input_gradient->resize(shape_.sizes[0], delta_.cols());
        const auto first_weights = weight(0);
        for_product_chunks(
            first_weights.cols(), delta_.cols(),
            [&](Eigen::Index start, Eigen::Index height, Eigen::Index column, Eigen::Index width) {
              transposed_weight_rows_times<Scalar>(*input_gradient, first_weights, delta_, nullptr,
                                                   start, height, column, width);
            });
      }
      break;
    }
    delta_next_.resize(shape_.sizes[layer], delta_.cols());
    const auto weights = weight(layer);
    const Matrix& previous_output = outputs_[layer - 1];
    // ReLU's derivative fused into the product (as a mask: the previous output > 0)
    const bool relu = shape_.hidden == Activation::kRelu;
    for_product_chunks(
        weights.cols(), delta_.cols(),
        [&](Eigen::Index start, Eigen::Index height, Eigen::Index column, Eigen::Index width) {
          transposed_weight_rows_times<Scalar>(delta_next_, weights, delta_,
                                               relu ? previous_output.data() : nullptr, start,
                                               height, column, width);
          if (relu)
            return;
          auto chunk = delta_next_.block(start, column, height, width);
          multiply_by_derivative(shape_.hidden, chunk,
                                 previous_output.block(start, column, height, width));
        });
    delta_.swap(delta_next_);
  }
}

template <typename Scalar>
std::vector<typename Mlp<Scalar>::Vector> Mlp<Scalar>::make_workspace() const {
  std::vector<Vector> work;
  for (int layer = 0; layer < layer_count(); ++layer)
    work.emplace_back(shape_.sizes[layer + 1]);
  return work;
}

template <typename Scalar>
void Mlp<Scalar>::forward_single(const Scalar* input, Scalar* output,
                                 std::vector<Vector>& work) const {
  Eigen::Map<const Vector> x(input, shape_.input_size());
  for (int layer = 0; layer < layer_count(); ++layer) {
    Vector& out = work[layer];
    if (layer == 0) {
      out.noalias() = weight(layer) * x;
    } else {
      out.noalias() = weight(layer) * work[layer - 1];
    }
    out += bias(layer);
    const bool last = layer + 1 == layer_count();
    apply_activation(last ? shape_.output : shape_.hidden, out);
  }
  Eigen::Map<Vector>(output, shape_.output_size()) =
      work.back() * static_cast<Scalar>(shape_.output_scale);
}

template class Mlp<float>;
template class Mlp<double>;

}  // namespace adr_imitation::core
