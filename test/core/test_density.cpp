// The importance-sampled log-density estimator against exact values.
#include <gtest/gtest.h>

#include <cmath>

#include "adr_imitation/core/vae.h"

namespace adr_imitation::core {
namespace {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;
constexpr double kLogTwoPi = 1.8378770664093454835606594728112;

double log_normal(double x, double mean, double sigma) {
  const double r = (x - mean) / sigma;
  return -0.5 * r * r - std::log(sigma) - 0.5 * kLogTwoPi;
}

VaeConfig one_dimensional_config() {
  VaeConfig config;
  config.state_dim = 2;
  config.action_dim = 1;
  config.latent_dim = 1;
  config.hidden = {16, 16};
  config.beta = 0.5;
  config.max_action = 1.0;
  return config;
}

// Exact log p(a|s) = log int p(a|s,z) N(z; 0, 1) dz by dense trapezoid quadrature. Needs
// q = prior (make_posterior_the_prior): then noise eps = z and a one-sample log_density()
// returns log p(a|s,z) + log N(z; 0, 1) - log q(z) = log p(a|s,z).
double quadrature_log_density(ConditionalVae<double>& vae, const Vector& state, double action) {
  const int points = 40001;
  const double low = -10.0, high = 10.0, dz = (high - low) / (points - 1);
  Matrix s(2, 1), a = Matrix::Constant(1, 1, action), noise(1, 1);
  s.col(0) = state;
  Vector out;
  std::vector<double> terms(points);
  double max_term = -1e300;
  for (int k = 0; k < points; ++k) {
    const double z = low + k * dz;
    noise(0, 0) = z;
    vae.log_density(s, a, noise, 1, out);
    terms[k] = out(0) + log_normal(z, 0.0, 1.0);
    max_term = std::max(max_term, terms[k]);
  }
  double sum = 0.0;
  for (int k = 0; k < points; ++k) {
    const double weight = (k == 0 || k == points - 1) ? 0.5 : 1.0;
    sum += weight * std::exp(terms[k] - max_term);
  }
  return max_term + std::log(sum * dz);
}

// Zeroes the encoder head so that q(z|s,a) = N(0, 1) exactly (mu = 0, log_std = 0).
void make_posterior_the_prior(ConditionalVae<double>& vae, const VaeConfig& config) {
  const int latent = config.resolved_latent_dim();
  const Eigen::Index encoder_size = MlpShape{
      {config.state_dim + config.action_dim, config.hidden[0],
       config.hidden[1]}}.parameter_count();
  const Eigen::Index head_size = MlpShape{{config.hidden.back(), 2 * latent}}.parameter_count();
  vae.parameters().segment(encoder_size, head_size).setZero();
}

TEST(ImportanceSampling, ExactWhenTheDecoderIgnoresTheLatent) {
  // decoder independent of z and q = prior: every importance weight equals p(a|s)
  // = N(a; dec(s), sigma^2), so the estimate is exact for any L
  VaeConfig config = one_dimensional_config();
  config.action_dim = 2;
  config.latent_dim = 2;
  ConditionalVae<double> vae(config);
  Rng rng(5);
  vae.initialize(rng);
  make_posterior_the_prior(vae, config);
  // zero the decoder's first-layer weights on the latent inputs (columns state_dim..)
  const Eigen::Index encoder_size =
      MlpShape{{config.state_dim + config.action_dim, 16, 16}}.parameter_count();
  const Eigen::Index head_size = MlpShape{{16, 4}}.parameter_count();
  Eigen::Map<Matrix> first_layer(vae.parameters().data() + encoder_size + head_size, 16,
                                 config.state_dim + 2);
  first_layer.rightCols(2).setZero();

  // the closed form: log N(a; dec(s), sigma^2 I) with dec evaluated by a separate network
  // bound to the VAE's decoder parameters
  MlpShape decoder_shape{
      {config.state_dim + 2, 16, 16, 2}, Activation::kRelu, Activation::kTanh, config.max_action};
  Mlp<double> decoder(decoder_shape);
  decoder.bind(vae.parameters().data() + encoder_size + head_size, nullptr);

  Matrix states(2, 3), actions(2, 3);
  rng.fill_normal(states);
  actions << 0.3, -0.2, 0.9, 0.1, 0.5, -0.7;
  Matrix decoder_input = Matrix::Zero(config.state_dim + 2, 3);
  decoder_input.topRows(2) = states;
  const Matrix mean = decoder.forward(decoder_input);
  const double sigma = config.decoder_sigma();
  for (int samples : {1, 7}) {
    Matrix noise(2, 3 * samples);
    rng.fill_normal(noise);
    Vector log_p;
    vae.log_density(states, actions, noise, samples, log_p);
    for (int i = 0; i < 3; ++i) {
      const double exact = log_normal(actions(0, i), mean(0, i), sigma) +
                           log_normal(actions(1, i), mean(1, i), sigma);
      EXPECT_NEAR(log_p(i), exact, 1e-10) << "samples " << samples << " column " << i;
    }
  }
}

TEST(ImportanceSampling, ConvergesToTheQuadratureValueAsSamplesGrow) {
  const VaeConfig config = one_dimensional_config();
  ConditionalVae<double> vae(config);
  Rng rng(21);
  vae.initialize(rng);
  vae.parameters() *= 2.5;  // a decoder with real dependence on z
  ConditionalVae<double> prior_vae = vae;
  make_posterior_the_prior(prior_vae, config);

  Vector state(2);
  state << 0.4, -1.1;
  Matrix s(2, 1);
  s.col(0) = state;
  Matrix a = Matrix::Constant(1, 1, 0.2);
  const double exact = quadrature_log_density(prior_vae, state, 0.2);
  ASSERT_TRUE(std::isfinite(exact));

  // mean absolute error over repeated estimates shrinks with L; large L is within 1e-2
  std::vector<double> errors;
  for (int samples : {1, 10, 100, 20000}) {
    double total = 0.0;
    const int repeats = 20;
    for (int r = 0; r < repeats; ++r) {
      Matrix noise(1, samples);
      rng.fill_normal(noise);
      Vector log_p;
      prior_vae.log_density(s, a, noise, samples, log_p);
      total += std::abs(log_p(0) - exact);
    }
    errors.push_back(total / repeats);
    std::printf("  L = %5d: mean |log p_IS - log p_exact| = %.5f\n", samples, errors.back());
  }
  EXPECT_GT(errors[0], errors[1]);
  EXPECT_GT(errors[1], errors[2]);
  EXPECT_GT(errors[2], errors[3]);
  EXPECT_LT(errors[3], 1e-2);
}

TEST(ImportanceSampling, LogSumExpStaysFiniteForExtremeWeights) {
  // a far-away action gives log weights near -1e4: a naive sum of exp() underflows to -inf
  VaeConfig config = one_dimensional_config();
  ConditionalVae<double> vae(config);
  Rng rng(2);
  vae.initialize(rng);
  Matrix s(2, 1), a = Matrix::Constant(1, 1, 40.0), noise(1, 50);
  s.setZero();
  rng.fill_normal(noise);
  Vector log_p;
  vae.log_density(s, a, noise, 50, log_p);
  EXPECT_TRUE(std::isfinite(log_p(0)));
  EXPECT_LT(log_p(0), -1000.0);
}

}  // namespace
}  // namespace adr_imitation::core
