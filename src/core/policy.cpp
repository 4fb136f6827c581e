#include "adr_imitation/core/policy.h"

namespace adr_imitation::core {

MlpShape policy_shape(int state_dim, int action_dim, const std::vector<int>& hidden,
                      double action_scale) {
  MlpShape shape;
  shape.sizes.push_back(state_dim);
  for (int width : hidden)
    shape.sizes.push_back(width);
  shape.sizes.push_back(action_dim);
  shape.hidden = Activation::kRelu;
  shape.output = Activation::kTanh;
  shape.output_scale = action_scale;
  return shape;
}

template <typename Scalar>
Policy<Scalar>::Policy(const MlpShape& shape)
    : network_(shape),
      parameters_(Vector::Zero(shape.parameter_count())),
      gradients_(Vector::Zero(shape.parameter_count())) {
  network_.bind(parameters_.data(), gradients_.data());
  workspace_ = network_.make_workspace();
}

template <typename Scalar>
Policy<Scalar>::Policy(const Policy& other)
    : network_(other.shape()), parameters_(other.parameters_), gradients_(other.gradients_) {
  network_.bind(parameters_.data(), gradients_.data());
  workspace_ = network_.make_workspace();
}

template <typename Scalar>
Policy<Scalar>& Policy<Scalar>::operator=(const Policy& other) {
  if (this != &other) {
    network_ = Mlp<Scalar>(other.shape());
    parameters_ = other.parameters_;
    gradients_ = other.gradients_;
    network_.bind(parameters_.data(), gradients_.data());
    workspace_ = network_.make_workspace();
  }
  return *this;
}

template <typename Scalar>
double Policy<Scalar>::weighted_squared_error(const Matrix& states, const Matrix& actions,
                                              const Vector* weights, double factor,
                                              bool accumulate_gradient) {
  network_.forward(states);
  return weighted_squared_error_of_forward(actions, weights, factor, accumulate_gradient);
}

template <typename Scalar>
double Policy<Scalar>::weighted_squared_error_of_forward(const Matrix& actions,
                                                         const Vector* weights, double factor,
                                                         bool accumulate_gradient) {
  residual_ = network_.output() - actions;
  const double normaliser = factor / static_cast<double>(residual_.size());
  double loss = 0.0;
  if (weights == nullptr) {
    loss = normaliser * static_cast<double>(residual_.squaredNorm());
  } else {
    loss = normaliser *
           static_cast<double>(residual_.colwise().squaredNorm().dot(weights->transpose()));
  }
  if (accumulate_gradient) {
    residual_ *= static_cast<Scalar>(2.0 * normaliser);
    if (weights != nullptr)
      residual_ = residual_ * weights->asDiagonal();
    network_.backward(residual_, nullptr);
  }
  return loss;
}

template class Policy<float>;
template class Policy<double>;

}  // namespace adr_imitation::core
