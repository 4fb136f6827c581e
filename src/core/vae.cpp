#include "adr_imitation/core/vae.h"

#include <cmath>
#include <stdexcept>

namespace adr_imitation::core {

namespace {
constexpr double kLogTwoPi = 1.8378770664093454835606594728112;
}

double VaeConfig::decoder_sigma() const {
  return std::sqrt(beta / 4.0);
}

bool VaeConfig::operator==(const VaeConfig& other) const {
  return state_dim == other.state_dim && action_dim == other.action_dim &&
         resolved_latent_dim() == other.resolved_latent_dim() && hidden == other.hidden &&
         beta == other.beta && max_action == other.max_action && log_std_min == other.log_std_min &&
         log_std_max == other.log_std_max;
}

template <typename Scalar>
ConditionalVae<Scalar>::ConditionalVae(const VaeConfig& config) : config_(config) {
  if (config.state_dim <= 0 || config.action_dim <= 0) {
    throw std::invalid_argument("ConditionalVae: state_dim and action_dim must be positive");
  }
  if (config.hidden.empty())
    throw std::invalid_argument("ConditionalVae: no hidden layers");
  if (!(config.beta > 0.0))
    throw std::invalid_argument("ConditionalVae: beta must be > 0");
  latent_dim_ = config.resolved_latent_dim();

  MlpShape encoder_shape;
  encoder_shape.sizes.push_back(config.state_dim + config.action_dim);
  for (int width : config.hidden)
    encoder_shape.sizes.push_back(width);
  encoder_shape.hidden = Activation::kRelu;
  encoder_shape.output = Activation::kRelu;
  encoder_ = Mlp<Scalar>(encoder_shape);

  MlpShape head_shape;
  head_shape.sizes = {config.hidden.back(), 2 * latent_dim_};
  head_shape.output = Activation::kIdentity;
  head_ = Mlp<Scalar>(head_shape);

  MlpShape decoder_shape;
  decoder_shape.sizes.push_back(config.state_dim + latent_dim_);
  for (int width : config.hidden)
    decoder_shape.sizes.push_back(width);
  decoder_shape.sizes.push_back(config.action_dim);
  decoder_shape.hidden = Activation::kRelu;
  decoder_shape.output = Activation::kTanh;
  decoder_shape.output_scale = config.max_action;
  decoder_ = Mlp<Scalar>(decoder_shape);

  const Eigen::Index total = encoder_shape.parameter_count() + head_shape.parameter_count() +
                             decoder_shape.parameter_count();
  parameters_ = Vector::Zero(total);
  gradients_ = Vector::Zero(total);
  bind();
}

template <typename Scalar>
ConditionalVae<Scalar>::ConditionalVae(const ConditionalVae& other)
    : config_(other.config_),
      latent_dim_(other.latent_dim_),
      encoder_(other.encoder_.shape()),
      head_(other.head_.shape()),
      decoder_(other.decoder_.shape()),
      parameters_(other.parameters_),
      gradients_(other.gradients_) {
  bind();
}

template <typename Scalar>
ConditionalVae<Scalar>& ConditionalVae<Scalar>::operator=(const ConditionalVae& other) {
  if (this != &other) {
    ConditionalVae copy(other);
    config_ = copy.config_;
    latent_dim_ = copy.latent_dim_;
    encoder_ = Mlp<Scalar>(copy.encoder_.shape());
    head_ = Mlp<Scalar>(copy.head_.shape());
    decoder_ = Mlp<Scalar>(copy.decoder_.shape());
    parameters_ = copy.parameters_;
    gradients_ = copy.gradients_;
    bind();
  }
  return *this;
}

template <typename Scalar>
void ConditionalVae<Scalar>::bind() {
  Scalar* parameters = parameters_.data();
  Scalar* gradients = gradients_.data();
  for (Mlp<Scalar>* net : {&encoder_, &head_, &decoder_}) {
    net->bind(parameters, gradients);
    parameters += net->shape().parameter_count();
    gradients += net->shape().parameter_count();
  }
}

template <typename Scalar>
void ConditionalVae<Scalar>::initialize(Rng& rng) {
  encoder_.initialize(rng);
  head_.initialize(rng);
  decoder_.initialize(rng);
}

template <typename Scalar>
void ConditionalVae<Scalar>::encode(const Matrix& states, const Matrix& actions) {
  const Eigen::Index batch = states.cols();
  encoder_input_.resize(config_.state_dim + config_.action_dim, batch);
  encoder_input_.topRows(config_.state_dim) = states;
  encoder_input_.bottomRows(config_.action_dim) = actions;
  const Matrix& head_output = head_.forward(encoder_.forward(encoder_input_));
  mean_ = head_output.topRows(latent_dim_);
  const auto raw = head_output.bottomRows(latent_dim_).array();
  const Scalar low = static_cast<Scalar>(config_.log_std_min);
  const Scalar high = static_cast<Scalar>(config_.log_std_max);
  // torch.clamp passes the gradient on [low, high] and blocks it outside
  clamp_active_ = (raw >= low) && (raw <= high);
  log_std_ = raw.max(low).min(high).matrix();
  std_ = log_std_.array().exp().matrix();
}

template <typename Scalar>
void ConditionalVae<Scalar>::encoder_backward(GradientStore store) {
  head_gradient_.resize(2 * latent_dim_, mean_gradient_.cols());
  head_gradient_.topRows(latent_dim_) = mean_gradient_;
  head_gradient_.bottomRows(latent_dim_) =
      clamp_active_.select(log_std_gradient_.array(), Scalar(0)).matrix();
  head_.backward(head_gradient_, &hidden_gradient_, store);
  encoder_.backward(hidden_gradient_, nullptr, store);
}

template <typename Scalar>
ElboTerms ConditionalVae<Scalar>::elbo(const Matrix& states, const Matrix& actions,
                                       const Matrix& noise, bool accumulate_gradient) {
  return elbo_terms(states, actions, noise,
                    accumulate_gradient ? std::optional(GradientStore::kAdd) : std::nullopt);
}

template <typename Scalar>
ElboTerms ConditionalVae<Scalar>::elbo_gradient(const Matrix& states, const Matrix& actions,
                                                const Matrix& noise) {
  // every parameter gets exactly one backward pass of one network, so each is written once
  return elbo_terms(states, actions, noise, GradientStore::kOverwrite);
}

template <typename Scalar>
ElboTerms ConditionalVae<Scalar>::elbo_terms(const Matrix& states, const Matrix& actions,
                                             const Matrix& noise,
                                             std::optional<GradientStore> store) {
  const Eigen::Index batch = states.cols();
  encode(states, actions);
  latent_ = mean_ + std_.cwiseProduct(noise);
  decoder_input_.resize(config_.state_dim + latent_dim_, batch);
  decoder_input_.topRows(config_.state_dim) = states;
  decoder_input_.bottomRows(latent_dim_) = latent_;
  const Matrix& decoded = decoder_.forward(decoder_input_);

  const double action_count = static_cast<double>(config_.action_dim * batch);
  const double latent_count = static_cast<double>(latent_dim_ * batch);
  ElboTerms terms;
  terms.reconstruction = static_cast<double>((decoded - actions).squaredNorm()) / action_count;
  terms.kl = -0.5 *
             static_cast<double>((Scalar(1) + Scalar(2) * log_std_.array() -
                                  mean_.array().square() - std_.array().square())
                                     .sum()) /
             latent_count;
  terms.loss = terms.reconstruction + config_.beta * terms.kl;
  if (!store)
    return terms;

  // reconstruction: d/du mean((u - a)^2)
  output_gradient_ = (decoded - actions) * static_cast<Scalar>(2.0 / action_count);
  decoder_.backward(output_gradient_, &decoder_input_gradient_, *store);
  const auto latent_gradient = decoder_input_gradient_.bottomRows(latent_dim_);
  // z = mu + std * eps, plus the KL terms d/dmu = mu, d/dlog_std = std^2 - 1
  const Scalar kl_scale = static_cast<Scalar>(config_.beta / latent_count);
  mean_gradient_ = latent_gradient + kl_scale * mean_;
  log_std_gradient_ = (latent_gradient.array() * noise.array() * std_.array() +
                       kl_scale * (std_.array().square() - Scalar(1)))
                          .matrix();
  encoder_backward(*store);
  return terms;
}

template <typename Scalar>
void ConditionalVae<Scalar>::log_density(const Matrix& states, const Matrix& actions,
                                         const Matrix& noise, int samples, Vector& log_density) {
  const Eigen::Index batch = states.cols();
  if (samples < 1 || noise.cols() != batch * samples || noise.rows() != latent_dim_) {
    throw std::invalid_argument("ConditionalVae::log_density: noise must be latent x batch*L");
  }
  encode(states, actions);
  const Eigen::Index columns = batch * samples;
  latent_.resize(latent_dim_, columns);
  decoder_input_.resize(config_.state_dim + latent_dim_, columns);
  for (Eigen::Index i = 0; i < batch; ++i) {
    for (int l = 0; l < samples; ++l) {
      const Eigen::Index column = i * samples + l;
      latent_.col(column) = mean_.col(i) + std_.col(i).cwiseProduct(noise.col(column));
      decoder_input_.col(column).head(config_.state_dim) = states.col(i);
    }
  }
  decoder_input_.bottomRows(latent_dim_) = latent_;
  const Matrix& decoded = decoder_.forward(decoder_input_);

  // log w = log N(a; dec, sigma^2 I) + log N(z; 0, I) - log N(z; mu, std^2), with
  // z = mu + std * eps the last term is -0.5 |eps|^2 - sum log std - Z/2 log 2pi
  const double sigma = config_.decoder_sigma();
  const double inverse_variance = 1.0 / (sigma * sigma);
  const double decoder_constant = -0.5 * config_.action_dim * (kLogTwoPi + std::log(sigma * sigma));
  log_weights_.resize(samples, batch);
  log_normaliser_.resize(batch);
  log_density.resize(batch);
  const double log_samples = std::log(static_cast<double>(samples));
  for (Eigen::Index i = 0; i < batch; ++i) {
    const double log_std_sum = static_cast<double>(log_std_.col(i).sum());
    double max_log_weight = -std::numeric_limits<double>::infinity();
    for (int l = 0; l < samples; ++l) {
      const Eigen::Index column = i * samples + l;
      const double residual =
          static_cast<double>((actions.col(i) - decoded.col(column)).squaredNorm());
      const double log_weight = decoder_constant - 0.5 * inverse_variance * residual -
                                0.5 * static_cast<double>(latent_.col(column).squaredNorm()) +
                                0.5 * static_cast<double>(noise.col(column).squaredNorm()) +
                                log_std_sum;
      log_weights_(l, i) = static_cast<Scalar>(log_weight);
      max_log_weight = std::max(max_log_weight, log_weight);
    }
    // stable logsumexp
    double sum = 0.0;
    for (int l = 0; l < samples; ++l) {
      sum += std::exp(static_cast<double>(log_weights_(l, i)) - max_log_weight);
    }
    log_normaliser_(i) = max_log_weight + std::log(sum);
    log_density(i) = static_cast<Scalar>(log_normaliser_(i) - log_samples);
  }
  density_actions_ = &actions;
  density_noise_ = &noise;
  density_samples_ = samples;
}

template <typename Scalar>
const typename ConditionalVae<Scalar>::Matrix& ConditionalVae<Scalar>::decode(
    const Matrix& states, const Matrix& latent) {
  decoder_input_.resize(config_.state_dim + latent_dim_, states.cols());
  decoder_input_.topRows(config_.state_dim) = states;
  decoder_input_.bottomRows(latent_dim_) = latent;
  return decoder_.forward(decoder_input_);
}

template <typename Scalar>
void ConditionalVae<Scalar>::log_density_backward(const Vector& coefficient) {
  const Matrix& actions = *density_actions_;
  const Matrix& noise = *density_noise_;
  const int samples = density_samples_;
  const Eigen::Index batch = actions.cols();
  const Eigen::Index columns = batch * samples;
  const double sigma = config_.decoder_sigma();
  const Scalar inverse_variance = static_cast<Scalar>(1.0 / (sigma * sigma));
  const Matrix& decoded = decoder_.output();

  // softmax responsibilities (with the forward pass's logsumexp) times the caller's
  // coefficient: dLoss/dlog w_il
  weight_gradient_.resize(samples, batch);
  for (Eigen::Index i = 0; i < batch; ++i) {
    for (int l = 0; l < samples; ++l) {
      const double responsibility =
          std::exp(static_cast<double>(log_weights_(l, i)) - log_normaliser_(i));
      weight_gradient_(l, i) = static_cast<Scalar>(responsibility * coefficient(i));
    }
  }
  output_gradient_.resize(config_.action_dim, columns);
  for (Eigen::Index i = 0; i < batch; ++i) {
    for (int l = 0; l < samples; ++l) {
      const Eigen::Index column = i * samples + l;
      output_gradient_.col(column) =
          (weight_gradient_(l, i) * inverse_variance) * (actions.col(i) - decoded.col(column));
    }
  }
  decoder_.backward(output_gradient_, &decoder_input_gradient_);

  mean_gradient_.setZero(latent_dim_, batch);
  log_std_gradient_.setZero(latent_dim_, batch);
  for (Eigen::Index i = 0; i < batch; ++i) {
    for (int l = 0; l < samples; ++l) {
      const Eigen::Index column = i * samples + l;
      const Scalar g = weight_gradient_(l, i);
      // d log w / dz: decoder term, prior term -z
      const auto latent_gradient =
          decoder_input_gradient_.col(column).tail(latent_dim_) - g * latent_.col(column);
      mean_gradient_.col(i) += latent_gradient;
      log_std_gradient_.col(i).array() +=
          latent_gradient.array() * noise.col(column).array() * std_.col(i).array() + g;
    }
  }
  encoder_backward();
}

template <typename Scalar>
double ConditionalVae<Scalar>::ade(const Matrix& sub_states, const Matrix& sub_actions,
                                   const Matrix& sub_noise, const Matrix& demo_states,
                                   const Matrix& demo_actions, const Matrix& demo_noise,
                                   int samples, double adversarial_weight,
                                   bool accumulate_gradient) {
  double loss = 0.0;
  Vector& log_p = ade_log_density_;
  Vector& coefficient = ade_coefficient_;
  // sign +1 for the suboptimal batch (density pushed down), -1 for demonstrations
  const auto one_batch = [&](const Matrix& states, const Matrix& actions, const Matrix& noise,
                             double sign) {
    log_density(states, actions, noise, samples, log_p);
    const Eigen::Index batch = states.cols();
    coefficient.resize(batch);
    double mean_sigmoid = 0.0;
    for (Eigen::Index i = 0; i < batch; ++i) {
      // sigmoid(exp(x)), its derivative sigmoid' (e) * e; exp capped to stay finite
      const double density = std::exp(std::min(static_cast<double>(log_p(i)), 700.0));
      const double sigmoid = 1.0 / (1.0 + std::exp(-density));
      mean_sigmoid += sigmoid;
      coefficient(i) = static_cast<Scalar>(sign * adversarial_weight / batch * sigmoid *
                                           (1.0 - sigmoid) * density);
    }
    loss += sign * adversarial_weight * mean_sigmoid / batch;
    if (accumulate_gradient)
      log_density_backward(coefficient);
  };
  one_batch(sub_states, sub_actions, sub_noise, +1.0);
  one_batch(demo_states, demo_actions, demo_noise, -1.0);
  return loss;
}

template class ConditionalVae<float>;
template class ConditionalVae<double>;

}  // namespace adr_imitation::core
