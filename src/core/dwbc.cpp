#include "adr_imitation/core/dwbc.h"

#include <algorithm>
#include <cmath>

namespace adr_imitation::core {

double dwbc_discriminator_risk(const Eigen::VectorXf& demo_logits,
                               const Eigen::VectorXf& all_logits, double eta,
                               Eigen::VectorXf* demo_gradient, Eigen::VectorXf* all_gradient) {
  const double demos = static_cast<double>(demo_logits.size());
  const double all = static_cast<double>(all_logits.size());
  double positive = 0.0, demo_negative = 0.0, all_negative = 0.0;
  for (Eigen::Index i = 0; i < demo_logits.size(); ++i) {
    positive += softplus(-demo_logits(i)) / demos;
    demo_negative += softplus(demo_logits(i)) / demos;
  }
  for (Eigen::Index i = 0; i < all_logits.size(); ++i)
    all_negative += softplus(all_logits(i)) / all;
  const double negative = all_negative - eta * demo_negative;
  const bool use_negative = negative >= 0.0;
  if (demo_gradient != nullptr && all_gradient != nullptr) {
    demo_gradient->resize(demo_logits.size());
    all_gradient->resize(all_logits.size());
    // below zero the unlabelled part has overfitted: the step then raises it back instead
    // (Kiryo et al.: gradient ascent on that part alone)
    const double sign = use_negative ? 1.0 : -1.0;
    for (Eigen::Index i = 0; i < demo_logits.size(); ++i) {
      const double d = sigmoid(demo_logits(i));
      // d softplus(-z)/dz = d - 1; d softplus(z)/dz = d
      const double positive_part = use_negative ? (d - 1.0) / demos : 0.0;
      (*demo_gradient)(i) = static_cast<float>(positive_part - sign * d / demos);
    }
    for (Eigen::Index i = 0; i < all_logits.size(); ++i)
      (*all_gradient)(i) = static_cast<float>(sign * sigmoid(all_logits(i)) / (eta * all));
  }
  return positive + std::max(0.0, negative) / eta;
}

void dwbc_policy_weights(const Eigen::VectorXf& demo_logits, const Eigen::VectorXf& all_logits,
                         double alpha, double eta, Eigen::VectorXf* demo_weights,
                         Eigen::VectorXf* all_weights) {
  const auto clipped = [](float logit) {
    return std::clamp(static_cast<float>(sigmoid(logit)), kDwbcMinD, kDwbcMaxD);
  };
  demo_weights->resize(demo_logits.size());
  all_weights->resize(all_logits.size());
  for (Eigen::Index i = 0; i < demo_logits.size(); ++i) {
    const float d = clipped(demo_logits(i));
    (*demo_weights)(i) = static_cast<float>(alpha - 1.0 - eta / (d * (1.0f - d)));
  }
  for (Eigen::Index i = 0; i < all_logits.size(); ++i) {
    const float d = clipped(all_logits(i));
    (*all_weights)(i) = d >= 0.5f ? d / (1.0f - d) : 0.0f;
  }
}

Eigen::VectorXd dwbc_sample_weights(const Eigen::VectorXf& logits,
                                    const std::vector<Source>& sources, double alpha, double eta) {
  // both terms of every sample, from the same clipped d as the policy's loss
  Eigen::VectorXf demo_terms, dataset_terms;
  dwbc_policy_weights(logits, logits, alpha, eta, &demo_terms, &dataset_terms);
  const auto demonstrations = std::count(sources.begin(), sources.end(), Source::kDemonstration);
  const double demo_scale =
      demonstrations > 0 ? static_cast<double>(sources.size()) / demonstrations : 0.0;
  Eigen::VectorXd weights(logits.size());
  for (Eigen::Index i = 0; i < logits.size(); ++i) {
    weights(i) = dataset_terms(i);
    if (sources[i] == Source::kDemonstration)
      weights(i) += demo_scale * demo_terms(i);
  }
  const double mean = weights.size() > 0 ? weights.mean() : 0.0;
  if (mean > 0.0)
    weights /= mean;
  return weights;
}

DwbcDiscriminator::DwbcDiscriminator(int state_dim, int action_dim, const std::vector<int>& hidden,
                                     double learning_rate, Rng& rng)
    : network_(state_dim + action_dim + 1, hidden, learning_rate, rng) {}

double DwbcDiscriminator::step(const Eigen::MatrixXf& inputs, Eigen::Index demo_count, double eta,
                               Eigen::VectorXf* demo_logits, Eigen::VectorXf* all_logits) {
  const double risk = risk_gradient(inputs, demo_count, eta, demo_logits, all_logits);
  network_.step();
  return risk;
}

double DwbcDiscriminator::risk_gradient(const Eigen::MatrixXf& inputs, Eigen::Index demo_count,
                                        double eta, Eigen::VectorXf* demo_logits,
                                        Eigen::VectorXf* all_logits) {
  const Eigen::MatrixXf& logits = network_.forward(inputs);
  const Eigen::Index all_count = inputs.cols() - demo_count;
  *demo_logits = logits.row(0).head(demo_count).transpose();
  *all_logits = logits.row(0).tail(all_count).transpose();
  const double risk = dwbc_discriminator_risk(*demo_logits, *all_logits, eta, &demo_logit_gradient_,
                                              &all_logit_gradient_);
  output_gradient_.resize(inputs.cols());
  output_gradient_ << demo_logit_gradient_, all_logit_gradient_;
  network_.backward(output_gradient_);
  return risk;
}

}  // namespace adr_imitation::core
