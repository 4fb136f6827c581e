#include "adr_imitation/core/scalar_network.h"

#include <algorithm>

namespace adr_imitation::core {

double relu_input_gradient_penalty(const MlpShape& shape, const float* parameters,
                                   const Eigen::MatrixXf& points, double coefficient,
                                   float* gradients) {
  using Matrix = Eigen::MatrixXf;
  using ConstMap = Eigen::Map<const Matrix>;
  const int layers = static_cast<int>(shape.sizes.size()) - 1;
  const Eigen::Index count = points.cols();
  // the weights and biases of each layer, and where they start in the parameter vector
  std::vector<const float*> weights(layers), biases(layers);
  std::vector<Eigen::Index> offsets(layers);
  Eigen::Index offset = 0;
  for (int l = 0; l < layers; ++l) {
    offsets[l] = offset;
    weights[l] = parameters + offset;
    offset += static_cast<Eigen::Index>(shape.sizes[l + 1]) * shape.sizes[l];
    biases[l] = parameters + offset;
    offset += shape.sizes[l + 1];
  }
  const auto weight = [&](int l) {
    return ConstMap(weights[l], shape.sizes[l + 1], shape.sizes[l]);
  };
  // forward: which hidden units are active at each point
  std::vector<Matrix> active(layers - 1);
  Matrix activation = points;
  for (int l = 0; l + 1 < layers; ++l) {
    Matrix pre = weight(l) * activation;
    pre.colwise() += Eigen::Map<const Eigen::VectorXf>(biases[l], shape.sizes[l + 1]);
    active[l] = (pre.array() > 0.0f).cast<float>().matrix();
    activation = pre.cwiseProduct(active[l]);
  }
  // backward: delta[l] = d f / d (pre-activation of hidden layer l), then the input gradient
  const float scale = static_cast<float>(shape.output_scale);
  std::vector<Matrix> delta(layers - 1);
  for (int l = layers - 2; l >= 0; --l) {
    const Matrix upstream =
        l == layers - 2 ? Matrix((scale * weight(layers - 1).transpose()).replicate(1, count))
                        : Matrix(weight(l + 1).transpose() * delta[l + 1]);
    delta[l] = upstream.cwiseProduct(active[l]);
  }
  const Matrix input_gradient = layers > 1
                                    ? Matrix(weight(0).transpose() * delta[0])
                                    : Matrix((scale * weight(0).transpose()).replicate(1, count));
  const Eigen::VectorXf norms = input_gradient.colwise().norm().transpose();
  const double penalty = (norms.array() - 1.0f).square().mean();
  if (gradients == nullptr || count == 0)
    return penalty;
  // dP/dg_k = 2 (||g_k|| - 1) g_k / ||g_k|| / count, times the coefficient
  Matrix tangent = input_gradient;
  for (Eigen::Index k = 0; k < count; ++k) {
    const float norm = std::max(norms(k), 1e-12f);
    tangent.col(k) *= static_cast<float>(coefficient * 2.0 * (norm - 1.0f) / norm / count);
  }
  // g_k . c_k = delta[l]_k' W_l t[l-1]_k with t the masked forward of c: dP/dW_l = delta[l] t'
  for (int l = 0; l < layers; ++l) {
    Eigen::Map<Matrix> weight_gradient(gradients + offsets[l], shape.sizes[l + 1], shape.sizes[l]);
    if (l + 1 < layers)
      weight_gradient.noalias() += delta[l] * tangent.transpose();
    else
      weight_gradient.noalias() += scale * tangent.rowwise().sum().transpose();
    if (l + 1 < layers)
      tangent = (weight(l) * tangent).cwiseProduct(active[l]);
  }
  return penalty;
}

ScalarNetwork::ScalarNetwork(int input_dim, const std::vector<int>& hidden, double learning_rate,
                             Rng& rng) {
  MlpShape shape;
  shape.sizes.push_back(input_dim);
  shape.sizes.insert(shape.sizes.end(), hidden.begin(), hidden.end());
  shape.sizes.push_back(1);
  shape.hidden = Activation::kRelu;
  shape.output = Activation::kIdentity;
  network_ = Mlp<float>(shape);
  parameters_.setZero(shape.parameter_count());
  gradients_.setZero(shape.parameter_count());
  network_.bind(parameters_.data(), gradients_.data());
  network_.initialize(rng);
  optimizer_ = Adam<float>(parameters_.size(), AdamConfig{learning_rate});
}

void ScalarNetwork::backward(const Eigen::VectorXf& output_gradient) {
  output_gradient_ = output_gradient.transpose();
  gradients_.setZero();
  network_.backward(output_gradient_, nullptr);
}

Eigen::VectorXd ScalarNetwork::evaluate(const Eigen::MatrixXf& inputs, Eigen::Index chunk) {
  Eigen::VectorXd outputs(inputs.cols());
  Eigen::MatrixXf part;
  for (Eigen::Index start = 0; start < inputs.cols(); start += chunk) {
    const Eigen::Index size = std::min(chunk, inputs.cols() - start);
    part = inputs.middleCols(start, size);
    outputs.segment(start, size) = network_.forward(part).row(0).transpose().cast<double>();
  }
  return outputs;
}

}  // namespace adr_imitation::core
