// DWBC, discriminator-weighted behaviour cloning (Xu et al., ICML 2022), a reward-free peer of
// ADR in the same trainer: a discriminator d(s, a, f) learns, by positive-unlabelled learning,
// to tell the demonstrations (positive) from the whole dataset (unlabelled), and the policy
// regresses the demonstrations and the dataset with weights from d. Its third input f is the
// policy's fit of (s, a); with the deterministic policy of this package -log pi(a|s) is the
// squared error up to a constant, so f = 1 - min(e, 10) / 10 for the sample's mean squared
// error e (normalised action units).
//
// Discriminator risk (non-negative PU, Kiryo et al. 2017, class prior eta), logits z:
//   R = mean_demo softplus(-z) + max(0, mean_all softplus(z) - eta mean_demo softplus(z)) / eta
// Policy loss, d = clip(sigmoid(z), 0.1, 0.9), one demonstration batch and one dataset batch:
//   L = mean_demo (alpha - 1 - eta / (d (1 - d))) e + mean_all [d >= 0.5] d / (1 - d) e
// (the paper's alpha BC term minus its demonstration correction plus its dataset correction,
// with the dataset samples the discriminator takes for non-expert, d < 0.5, left out).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "adr_imitation/core/dataset.h"
#include "adr_imitation/core/scalar_network.h"

namespace adr_imitation::core {

/// The lower and upper bound of d in the policy weights.
inline constexpr float kDwbcMinD = 0.1f, kDwbcMaxD = 0.9f;

/// The discriminator's feature of the policy's fit from a sample's mean squared error.
inline float dwbc_fit_feature(float squared_error) {
  return 1.0f - std::min(squared_error, 10.0f) / 10.0f;
}

/// The discriminator's risk R for the logits of a demonstration batch and a dataset batch;
/// with non-null gradients also the gradient to descend: dR/dz while the unlabelled part
/// N = mean_all softplus(z) - eta mean_demo softplus(z) is >= 0, and -dN/dz / eta (raising N
/// back) while it is below zero, as non-negative PU learning does.
double dwbc_discriminator_risk(const Eigen::VectorXf& demo_logits,
                               const Eigen::VectorXf& all_logits, double eta,
                               Eigen::VectorXf* demo_gradient, Eigen::VectorXf* all_gradient);

/// The policy's per-sample weights: demonstrations alpha - 1 - eta / (d (1 - d)), dataset
/// samples d / (1 - d) when d >= 0.5 and 0 otherwise, d the clipped sigmoid of the logits.
void dwbc_policy_weights(const Eigen::VectorXf& demo_logits, const Eigen::VectorXf& all_logits,
                         double alpha, double eta, Eigen::VectorXf* demo_weights,
                         Eigen::VectorXf* all_weights);

/// The regression weight every sample of the dataset effectively gets in the policy loss L
/// (mean 1 over the dataset), from the discriminator's logit of each sample (`logits`, one per
/// sample of `sources`): the dataset term [d >= 0.5] d / (1 - d) for every sample, plus for a
/// demonstration (N / M) (alpha - 1 - eta / (d (1 - d))), N samples of which M are
/// demonstrations (a demonstration batch of the same size as the dataset batch draws each
/// demonstration N / M times as often). Divided by its mean, which is positive since the
/// demonstration term is (TrainerConfig::validate()).
Eigen::VectorXd dwbc_sample_weights(const Eigen::VectorXf& logits,
                                    const std::vector<Source>& sources, double alpha, double eta);

/// The discriminator network, its parameters and its optimiser.
class DwbcDiscriminator {
 public:
  DwbcDiscriminator() = default;
  /// Inputs [state; action; f]: state_dim + action_dim + 1 rows. ReLU hidden layers, one logit.
  DwbcDiscriminator(int state_dim, int action_dim, const std::vector<int>& hidden,
                    double learning_rate, Rng& rng);
  DwbcDiscriminator(const DwbcDiscriminator&) = delete;
  DwbcDiscriminator& operator=(const DwbcDiscriminator&) = delete;
  DwbcDiscriminator(DwbcDiscriminator&&) = delete;

  /// `inputs`: the demonstration batch's columns, then the dataset batch's (`demo_count` and
  /// the rest). Writes their logits, then takes one Adam step on the risk R of those logits.
  /// Returns R (before the step).
  double step(const Eigen::MatrixXf& inputs, Eigen::Index demo_count, double eta,
              Eigen::VectorXf* demo_logits, Eigen::VectorXf* all_logits);
  /// The same without the step: R, the logits, and dR/dparameters in gradients().
  double risk_gradient(const Eigen::MatrixXf& inputs, Eigen::Index demo_count, double eta,
                       Eigen::VectorXf* demo_logits, Eigen::VectorXf* all_logits);

  Eigen::VectorXf& parameters() { return network_.parameters(); }
  const Eigen::VectorXf& gradients() const { return network_.gradients(); }
  ScalarNetwork& network() { return network_; }

 private:
  ScalarNetwork network_;
  Eigen::VectorXf output_gradient_, demo_logit_gradient_, all_logit_gradient_;
};

}  // namespace adr_imitation::core
