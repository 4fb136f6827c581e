#include "adr_imitation/core/demodice.h"

#include <algorithm>
#include <cmath>

namespace adr_imitation::core {

namespace {
// log(1 + exp(x)) without overflow
double softplus(double x) {
  return x > 0 ? x + std::log1p(std::exp(-x)) : std::log1p(std::exp(x));
}
double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}
}  // namespace

double demodice_discriminator_loss(const Eigen::VectorXf& expert_logits,
                                   const Eigen::VectorXf& union_logits,
                                   Eigen::VectorXf* expert_gradient,
                                   Eigen::VectorXf* union_gradient) {
  const double experts = static_cast<double>(expert_logits.size());
  const double unions = static_cast<double>(union_logits.size());
  double loss = 0.0;
  for (Eigen::Index i = 0; i < expert_logits.size(); ++i)
    loss += softplus(-expert_logits(i)) / experts;
  for (Eigen::Index i = 0; i < union_logits.size(); ++i)
    loss += softplus(union_logits(i)) / unions;
  if (expert_gradient != nullptr && union_gradient != nullptr) {
    expert_gradient->resize(expert_logits.size());
    union_gradient->resize(union_logits.size());
    // d softplus(-z)/dz = sigmoid(z) - 1; d softplus(z)/dz = sigmoid(z)
    for (Eigen::Index i = 0; i < expert_logits.size(); ++i)
      (*expert_gradient)(i) = static_cast<float>((sigmoid(expert_logits(i)) - 1.0) / experts);
    for (Eigen::Index i = 0; i < union_logits.size(); ++i)
      (*union_gradient)(i) = static_cast<float>(sigmoid(union_logits(i)) / unions);
  }
  return loss;
}

double demodice_value_loss(const Eigen::VectorXf& initial_values, const Eigen::VectorXf& values,
                           const Eigen::VectorXf& next_values, const Eigen::VectorXf& rewards,
                           double gamma, double alpha, Eigen::VectorXf* initial_gradient,
                           Eigen::VectorXf* value_gradient, Eigen::VectorXf* next_gradient) {
  const Eigen::Index count = values.size();
  const double scale = 1.0 + alpha;
  // x_i = A_i / (1 + alpha); log mean exp(x) = m + log mean exp(x - m)
  Eigen::VectorXd scaled(count);
  for (Eigen::Index i = 0; i < count; ++i) {
    scaled(i) = (static_cast<double>(rewards(i)) + gamma * next_values(i) - values(i)) / scale;
  }
  const double largest = count > 0 ? scaled.maxCoeff() : 0.0;
  const Eigen::VectorXd shifted = (scaled.array() - largest).exp().matrix();
  const double sum = shifted.sum();
  const double initial_mean = initial_values.cast<double>().mean();
  const double loss =
      (1.0 - gamma) * initial_mean + scale * (largest + std::log(sum / static_cast<double>(count)));
  if (initial_gradient != nullptr && value_gradient != nullptr && next_gradient != nullptr) {
    initial_gradient->setConstant(initial_values.size(),
                                  static_cast<float>((1.0 - gamma) / initial_values.size()));
    value_gradient->resize(count);
    next_gradient->resize(count);
    // dL/dA_i = softmax(x)_i; dA/dnu(s) = -1, dA/dnu(s') = gamma
    for (Eigen::Index i = 0; i < count; ++i) {
      const double share = shifted(i) / sum;
      (*value_gradient)(i) = static_cast<float>(-share);
      (*next_gradient)(i) = static_cast<float>(gamma * share);
    }
  }
  return loss;
}

Eigen::VectorXd demodice_weights(const Eigen::VectorXd& advantages, double alpha) {
  if (advantages.size() == 0)
    return advantages;
  const double largest = advantages.maxCoeff();
  Eigen::VectorXd weights = ((advantages.array() - largest) / (1.0 + alpha)).exp().matrix();
  return weights / weights.mean();
}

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

Transitions transitions_of(const std::vector<std::int64_t>& episode_ids) {
  Transitions transitions;
  const std::int64_t count = static_cast<std::int64_t>(episode_ids.size());
  transitions.next.resize(episode_ids.size());
  for (std::int64_t i = 0; i < count; ++i) {
    const bool continues = i + 1 < count && episode_ids[i + 1] == episode_ids[i];
    transitions.next[i] = continues ? i + 1 : i;
    if (i == 0 || episode_ids[i - 1] != episode_ids[i])
      transitions.initial.push_back(i);
  }
  return transitions;
}

}  // namespace adr_imitation::core
