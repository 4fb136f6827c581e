// Dense feed-forward networks on Eigen: batched forward/backward and an allocation-free
// single-sample forward. Samples are columns (features x batch, column-major).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "adr_imitation/core/random.h"

namespace adr_imitation::core {

/// Element-wise activation applied after a linear layer.
enum class Activation : std::uint8_t { kIdentity = 0, kRelu = 1, kTanh = 2 };

/// How backward() stores the parameter gradients it computes.
enum class GradientStore : std::uint8_t {
  kAdd,        ///< added to the bound gradient storage
  kOverwrite,  ///< written over it (no zeroing needed before; the same values as zeroing, then
               ///< kAdd)
};

/// Shape of a network: layer widths from input to output, the activation of the hidden layers,
/// that of the output layer and a constant factor applied after the output activation.
struct MlpShape {
  std::vector<int> sizes;  ///< {input, hidden..., output}; at least two entries
  Activation hidden = Activation::kRelu;
  Activation output = Activation::kIdentity;
  double output_scale = 1.0;

  /// Number of weights and biases.
  Eigen::Index parameter_count() const;
  int input_size() const { return sizes.front(); }
  int output_size() const { return sizes.back(); }
  bool operator==(const MlpShape& other) const;
};

/// A multilayer perceptron y = scale * f_out(W_n ... f(W_1 x + b_1) ... + b_n).
///
/// Parameters and gradients live in storage owned by the caller (bind()), laid out layer by
/// layer as W (out x in, column-major) then b, so that one optimiser and one serialiser can
/// handle several networks held in one flat vector. forward() caches what backward() needs;
/// buffers are resized only when the batch size changes.
template <typename Scalar>
class Mlp {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using MatrixMap = Eigen::Map<Matrix>;
  using VectorMap = Eigen::Map<Vector>;

  Mlp() = default;
  explicit Mlp(MlpShape shape);

  const MlpShape& shape() const { return shape_; }
  int layer_count() const { return static_cast<int>(shape_.sizes.size()) - 1; }

  /// Points the network at caller-owned parameter and gradient storage of
  /// shape().parameter_count() scalars each. `gradients` may be null (inference only).
  void bind(Scalar* parameters, Scalar* gradients);

  /// PyTorch's default nn.Linear initialisation: W and b uniform in +-1/sqrt(fan_in).
  void initialize(Rng& rng);

  /// Batched forward pass; `input` (input_size x batch) must stay alive until backward().
  const Matrix& forward(const Matrix& input);

  /// Backward pass for the last forward(): `output_gradient` is dLoss/dOutput. Parameter
  /// gradients are ADDED to the bound gradient storage, or written over it with
  /// GradientStore::kOverwrite. When `input_gradient` is not null it receives dLoss/dInput.
  void backward(const Matrix& output_gradient, Matrix* input_gradient,
                GradientStore store = GradientStore::kAdd);

  /// Output of the last forward() (scaled), valid until the next forward().
  const Matrix& output() const {
    return shape_.output_scale == 1.0 ? outputs_.back() : scaled_output_;
  }

  /// Single-sample forward with no heap allocation: `work` must come from make_workspace().
  void forward_single(const Scalar* input, Scalar* output, std::vector<Vector>& work) const;

  /// Buffers for forward_single(), one per layer.
  std::vector<Vector> make_workspace() const;

  MatrixMap weight(int layer);
  VectorMap bias(int layer);
  Eigen::Map<const Matrix> weight(int layer) const;
  Eigen::Map<const Vector> bias(int layer) const;

 private:
  MatrixMap weight_gradient(int layer);
  VectorMap bias_gradient(int layer);

  MlpShape shape_;
  std::vector<Eigen::Index> offsets_;  // start of each layer's W in the flat storage
  Scalar* parameters_ = nullptr;
  Scalar* gradients_ = nullptr;
  const Matrix* input_ = nullptr;
  std::vector<Matrix> outputs_;  // post-activation output of each layer (before scale)
  Matrix scaled_output_;
  Matrix delta_;
  Matrix delta_next_;
  Vector bias_sums_;  // a layer's bias gradient of one backward pass
};

extern template class Mlp<float>;
extern template class Mlp<double>;

}  // namespace adr_imitation::core
