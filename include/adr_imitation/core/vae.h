// Conditional VAE density model of actions given states (SPOT / ADR style): ELBO training,
// the importance-sampled log-density estimator and its gradient (used by ADE).
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "adr_imitation/core/mlp.h"
#include "adr_imitation/core/random.h"

namespace adr_imitation::core {

/// Sizes and constants of a conditional VAE. Reference values (the paper's): hidden
/// {750, 750}, latent 2 * action_dim, beta 0.5, log_std clamped to [-4, 15].
struct VaeConfig {
  int state_dim = 0;
  int action_dim = 0;
  int latent_dim = 0;  ///< 0 means 2 * action_dim
  std::vector<int> hidden = {750, 750};
  double beta = 0.5;        ///< KL weight; also sets the decoder sigma = sqrt(beta / 4)
  double max_action = 1.0;  ///< decoder output = max_action * tanh(.)
  double log_std_min = -4.0;
  double log_std_max = 15.0;

  int resolved_latent_dim() const { return latent_dim > 0 ? latent_dim : 2 * action_dim; }
  /// Standard deviation of the Gaussian decoder used by the density estimator.
  double decoder_sigma() const;
  bool operator==(const VaeConfig& other) const;
};

/// Loss parts of one ELBO evaluation.
struct ElboTerms {
  double reconstruction = 0.0;  ///< mean over batch and action of (decoded - a)^2
  double kl = 0.0;              ///< mean over batch and latent of KL(q(z|s,a) || N(0, I))
  double loss = 0.0;            ///< reconstruction + beta * kl
};

/// q(z|s,a) = N(mu, diag(std^2)) from an encoder [s, a] -> hidden -> (mu, log_std);
/// p(a|s,z) with mean max_action * tanh(decoder([s, z])).
///
/// All batched inputs are column-per-sample matrices. Parameters of the encoder, its heads and
/// the decoder are stored in one flat vector (parameters()) with a matching gradient vector that
/// the loss functions ADD to (call zero_gradients() before each step).
template <typename Scalar>
class ConditionalVae {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  ConditionalVae() = default;
  explicit ConditionalVae(const VaeConfig& config);
  ConditionalVae(const ConditionalVae& other);
  ConditionalVae& operator=(const ConditionalVae& other);

  const VaeConfig& config() const { return config_; }
  int latent_dim() const { return latent_dim_; }

  /// PyTorch-default initialisation of every layer.
  void initialize(Rng& rng);

  Vector& parameters() { return parameters_; }
  const Vector& parameters() const { return parameters_; }
  Vector& gradients() { return gradients_; }
  void zero_gradients() { gradients_.setZero(); }

  /// ELBO loss of a batch with the given reparameterisation noise (latent_dim x batch);
  /// with `accumulate_gradient` its gradient is added to gradients().
  ElboTerms elbo(const Matrix& states, const Matrix& actions, const Matrix& noise,
                 bool accumulate_gradient);

  /// The same loss with its gradient written over gradients(): the values of zero_gradients()
  /// followed by elbo(..., true), without the pass over the gradients that zeroes them (a
  /// training step's other passes are Adam's).
  ElboTerms elbo_gradient(const Matrix& states, const Matrix& actions, const Matrix& noise);

  /// Importance-sampled log p(a|s) for every column: noise is latent_dim x (batch * samples),
  /// column i * samples + l holding sample l of column i. Writes `log_density` (batch).
  void log_density(const Matrix& states, const Matrix& actions, const Matrix& noise, int samples,
                   Vector& log_density);

  /// Decoder means max_action * tanh(dec([s, z])) for the columns of states and latents: with
  /// z ~ N(0, I) these are samples of the model's actions (without the decoder noise).
  const Matrix& decode(const Matrix& states, const Matrix& latent);

  /// Adds sum_i coefficient(i) * d log_density(i) / d parameters to gradients(), for the
  /// last log_density() call (whose inputs must still be alive).
  void log_density_backward(const Vector& coefficient);

  /// The ADE loss lambda * (mean_sub sigmoid(exp(logP)) - mean_demo sigmoid(exp(logP))) with
  /// the estimator above on both batches; with `accumulate_gradient` adds its gradient.
  double ade(const Matrix& sub_states, const Matrix& sub_actions, const Matrix& sub_noise,
             const Matrix& demo_states, const Matrix& demo_actions, const Matrix& demo_noise,
             int samples, double adversarial_weight, bool accumulate_gradient);

 private:
  void bind();
  void encode(const Matrix& states, const Matrix& actions);
  // dLoss/dmu and dLoss/dlog_std (clamped value) -> encoder parameter gradients
  void encoder_backward(GradientStore store = GradientStore::kAdd);
  // the ELBO; its gradient stored as `store` says, when given
  ElboTerms elbo_terms(const Matrix& states, const Matrix& actions, const Matrix& noise,
                       std::optional<GradientStore> store);

  VaeConfig config_;
  int latent_dim_ = 0;
  Mlp<Scalar> encoder_;  // [s, a] -> hidden (ReLU output)
  Mlp<Scalar> head_;     // hidden -> [mu; log_std_raw]
  Mlp<Scalar> decoder_;  // [s, z] -> action (tanh * max_action)
  Vector parameters_;
  Vector gradients_;

  // caches of the last forward pass
  Matrix encoder_input_;
  Matrix mean_;
  Matrix log_std_;  // clamped
  Matrix std_;
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> clamp_active_;
  Matrix latent_;
  Matrix decoder_input_;
  Matrix decoder_input_gradient_;
  Matrix head_gradient_;
  Matrix hidden_gradient_;
  Matrix output_gradient_;
  Matrix mean_gradient_;
  Matrix log_std_gradient_;
  // density estimator caches
  const Matrix* density_actions_ = nullptr;
  const Matrix* density_noise_ = nullptr;
  int density_samples_ = 0;
  Matrix log_weights_;              // samples x batch
  Eigen::VectorXd log_normaliser_;  // logsumexp of each column of log_weights_
  Matrix weight_gradient_;          // dLoss/dlog w, samples x batch
  Vector ade_log_density_, ade_coefficient_;
};

extern template class ConditionalVae<float>;
extern template class ConditionalVae<double>;

}  // namespace adr_imitation::core
