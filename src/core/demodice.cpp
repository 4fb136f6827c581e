#include "adr_imitation/core/demodice.h"

#include <algorithm>
#include <cmath>

namespace adr_imitation::core {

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
