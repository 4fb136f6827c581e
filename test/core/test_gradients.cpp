// Finite-difference checks of every analytic gradient of the learning core (double precision).
#include <gtest/gtest.h>

#include <limits>

#include "adr_imitation/core/gemm.h"
#include "adr_imitation/core/mlp.h"
#include "adr_imitation/core/policy.h"
#include "adr_imitation/core/threading.h"
#include "adr_imitation/core/vae.h"
#include "gradient_check.h"

namespace adr_imitation::core {
namespace {

using testing::max_gradient_error;
using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

constexpr double kTolerance = 1e-6;

Matrix random_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols, double scale = 1.0) {
  Matrix m(rows, cols);
  rng.fill_normal(m);
  return m * scale;
}

// The loss sum(weights .* net(input)): its parameter gradient (from `gradients`, bound to
// `net` with `parameters`) and its input gradient against central differences.
void expect_gradients_match_finite_differences(Mlp<double>& net, Vector& parameters,
                                               Vector& gradients, Matrix& input,
                                               const Matrix& weights) {
  const auto loss = [&] { return (net.forward(input).array() * weights.array()).sum(); };
  gradients.setZero();
  net.forward(input);
  Matrix input_gradient;
  net.backward(weights, &input_gradient);
  EXPECT_LT(max_gradient_error(parameters, gradients, loss), kTolerance);

  Vector input_flat = Eigen::Map<Vector>(input.data(), input.size());
  const Vector analytic_input = Eigen::Map<Vector>(input_gradient.data(), input_gradient.size());
  const Eigen::Index rows = input.rows(), columns = input.cols();
  const auto input_loss = [&] {
    input = Eigen::Map<Matrix>(input_flat.data(), rows, columns);
    return loss();
  };
  EXPECT_LT(max_gradient_error(input_flat, analytic_input, input_loss), kTolerance);
}

struct MlpCase {
  Activation hidden;
  Activation output;
  double scale;
};

class MlpGradientTest : public ::testing::TestWithParam<MlpCase> {};

TEST_P(MlpGradientTest, ParametersAndInputMatchFiniteDifferences) {
  const MlpCase c = GetParam();
  MlpShape shape{{4, 7, 6, 3}, c.hidden, c.output, c.scale};
  Mlp<double> net(shape);
  Vector parameters(shape.parameter_count()), gradients(shape.parameter_count());
  net.bind(parameters.data(), gradients.data());
  Rng rng(3);
  net.initialize(rng);
  parameters *= 2.0;  // larger weights exercise the tanh curvature
  Matrix input = random_matrix(rng, 4, 5);
  expect_gradients_match_finite_differences(net, parameters, gradients, input,
                                            random_matrix(rng, 3, 5));
}

INSTANTIATE_TEST_SUITE_P(Activations, MlpGradientTest,
                         ::testing::Values(MlpCase{Activation::kRelu, Activation::kIdentity, 1.0},
                                           MlpCase{Activation::kRelu, Activation::kTanh, 2.5},
                                           MlpCase{Activation::kTanh, Activation::kRelu, 1.0},
                                           MlpCase{Activation::kTanh, Activation::kTanh, 0.5}));

// On several threads the products are cut into chunks: by rows, or by columns where a layer has
// fewer rows than a chunk (here the 3 outputs and the 13-row input gradient).
class MlpChunksTest : public ::testing::Test {
 protected:
  void TearDown() override { configure_threads(1); }
};

TEST_F(MlpChunksTest, ProductsCutOverThreadsGiveTheSameOutputAndGradients) {
  const MlpShape shape{{13, 150, 70, 3}, Activation::kRelu, Activation::kTanh, 1.0};
  Mlp<float> net(shape);
  Eigen::VectorXf parameters(shape.parameter_count()), gradients(shape.parameter_count());
  net.bind(parameters.data(), gradients.data());
  Rng rng(5);
  net.initialize(rng);
  Eigen::MatrixXf input(13, 200), output_gradient(3, 200);
  rng.fill_normal(input);
  rng.fill_normal(output_gradient);
  struct Result {
    Eigen::MatrixXf output, input_gradient;
    Eigen::VectorXf gradients;
  };
  const auto run = [&](int threads) {
    configure_threads(threads);
    Result result;
    gradients.setZero();
    result.output = net.forward(input);
    net.backward(output_gradient, &result.input_gradient);
    result.gradients = gradients;
    return result;
  };
  const Result one = run(1), three = run(3);
  if (gemm_kernel() != GemmKernel::kEigen) {
    // the blocked kernels sum every element in the same order however a product is cut
    EXPECT_EQ(one.output, three.output);
    EXPECT_EQ(one.input_gradient, three.input_gradient);
    EXPECT_EQ(one.gradients, three.gradients);
  } else {
    EXPECT_LT((one.output - three.output).norm(), 1e-5f * one.output.norm());
    EXPECT_LT((one.input_gradient - three.input_gradient).norm(),
              1e-5f * one.input_gradient.norm());
    EXPECT_LT((one.gradients - three.gradients).norm(), 1e-5f * one.gradients.norm());
  }
}

TEST_F(MlpChunksTest, GradientsCutByColumnsMatchFiniteDifferences) {
  configure_threads(3);
  const MlpShape shape{{4, 9, 2}, Activation::kTanh, Activation::kTanh, 1.5};
  Mlp<double> net(shape);
  Vector parameters(shape.parameter_count()), gradients(shape.parameter_count());
  net.bind(parameters.data(), gradients.data());
  Rng rng(7);
  net.initialize(rng);
  Matrix input = random_matrix(rng, 4, 130);  // three column chunks of every product
  expect_gradients_match_finite_differences(net, parameters, gradients, input,
                                            random_matrix(rng, 2, 130));
}

TEST(MlpSingleSample, MatchesBatchedForward) {
  MlpShape shape{{5, 8, 2}, Activation::kRelu, Activation::kTanh, 3.0};
  Mlp<double> net(shape);
  Vector parameters(shape.parameter_count());
  net.bind(parameters.data(), nullptr);
  Rng rng(1);
  net.initialize(rng);
  const Matrix input = random_matrix(rng, 5, 4);
  const Matrix batched = net.forward(input);
  auto work = net.make_workspace();
  for (int col = 0; col < 4; ++col) {
    Vector single(2);
    net.forward_single(input.col(col).data(), single.data(), work);
    EXPECT_LT((single - batched.col(col)).norm(), 1e-12);
  }
}

TEST(PolicyGradient, WeightedRegressionMatchesFiniteDifferences) {
  // per-sample weights and a scalar factor (the reference batch-mean mode's lambda * mean(w))
  Policy<double> policy(policy_shape(3, 2, {6, 5}, 1.0));
  Rng rng(8);
  policy.initialize(rng);
  const Matrix states = random_matrix(rng, 3, 7);
  const Matrix actions = random_matrix(rng, 2, 7, 0.5);
  Vector weights(7);
  weights << 0.0, 0.5, 1.0, 2.0, 0.1, 3.0, -0.7;  // negative like the reference per-sample mode
  const Vector* no_weights = nullptr;
  const Vector* with_weights = &weights;
  for (const Vector* w : {no_weights, with_weights}) {
    for (double factor : {1.0, 14.0, -0.3}) {
      policy.zero_gradients();
      policy.weighted_squared_error(states, actions, w, factor, true);
      const Vector analytic = policy.gradients();
      const auto loss = [&] {
        return policy.weighted_squared_error(states, actions, w, factor, false);
      };
      EXPECT_LT(max_gradient_error(policy.parameters(), analytic, loss), kTolerance)
          << "weights " << (w != nullptr) << " factor " << factor;
    }
  }
  // the loss itself against its definition
  const Matrix residual = policy.forward(states) - actions;
  const double expected =
      2.0 / 14.0 * (residual.colwise().squaredNorm().transpose().cwiseProduct(weights)).sum();
  EXPECT_NEAR(policy.weighted_squared_error(states, actions, &weights, 2.0, false), expected,
              1e-12);
}

VaeConfig small_vae_config() {
  VaeConfig config;
  config.state_dim = 3;
  config.action_dim = 2;
  config.latent_dim = 3;
  config.hidden = {6, 5};
  config.beta = 0.5;
  config.max_action = 1.5;
  return config;
}

struct VaeFixture {
  explicit VaeFixture(VaeConfig config, double parameter_scale = 1.0) : vae(config), rng(11) {
    vae.initialize(rng);
    vae.parameters() *= parameter_scale;
    states = random_matrix(rng, config.state_dim, batch);
    actions = random_matrix(rng, config.action_dim, batch, 0.5);
    elbo_noise = random_matrix(rng, vae.latent_dim(), batch);
    density_noise = random_matrix(rng, vae.latent_dim(), batch * samples);
    other_states = random_matrix(rng, config.state_dim, batch + 1);
    other_actions = random_matrix(rng, config.action_dim, batch + 1, 0.5);
    other_noise = random_matrix(rng, vae.latent_dim(), (batch + 1) * samples);
  }
  const int batch = 4;
  const int samples = 3;
  ConditionalVae<double> vae;
  Rng rng;
  Matrix states, actions, elbo_noise, density_noise, other_states, other_actions, other_noise;
};

TEST(VaeGradient, ElboMatchesFiniteDifferences) {
  VaeFixture f(small_vae_config());
  f.vae.zero_gradients();
  f.vae.elbo(f.states, f.actions, f.elbo_noise, true);
  const Vector analytic = f.vae.gradients();
  const auto loss = [&] { return f.vae.elbo(f.states, f.actions, f.elbo_noise, false).loss; };
  EXPECT_LT(max_gradient_error(f.vae.parameters(), analytic, loss), kTolerance);
}

TEST(VaeGradient, ElboGradientWritesWhatZeroingAndAddingGive) {
  VaeConfig config;
  config.state_dim = 5;
  config.action_dim = 2;
  config.hidden = {90, 70};  // rows cut into chunks on several threads, and by columns
  for (int threads : {1, 3}) {
    configure_threads(threads);
    ConditionalVae<float> vae(config);
    Rng rng(11);
    vae.initialize(rng);
    Eigen::MatrixXf states(5, 120), actions(2, 120), noise(vae.latent_dim(), 120);
    rng.fill_normal(states);
    rng.fill_normal(actions);
    rng.fill_normal(noise);
    vae.zero_gradients();
    const ElboTerms added = vae.elbo(states, actions, noise, true);
    const Eigen::VectorXf expected = vae.gradients();
    // whatever the storage held before (here NaN) is written over
    vae.gradients().setConstant(std::numeric_limits<float>::quiet_NaN());
    const ElboTerms written = vae.elbo_gradient(states, actions, noise);
    EXPECT_EQ(written.loss, added.loss);
    EXPECT_EQ(vae.gradients(), expected) << threads << " threads";
  }
  configure_threads(1);
}

TEST(VaeGradient, ElboClampEdgesBlockTheGradient) {
  // a narrow clamp range puts most log_std values outside it: their gradient must vanish
  VaeConfig config = small_vae_config();
  config.log_std_min = -0.05;
  config.log_std_max = 0.05;
  VaeFixture f(config, 3.0);
  f.vae.zero_gradients();
  f.vae.elbo(f.states, f.actions, f.elbo_noise, true);
  const Vector analytic = f.vae.gradients();
  const auto loss = [&] { return f.vae.elbo(f.states, f.actions, f.elbo_noise, false).loss; };
  EXPECT_LT(max_gradient_error(f.vae.parameters(), analytic, loss), kTolerance);

  // with every value clamped the log_std head receives no gradient at all
  config.log_std_min = 1.0;
  config.log_std_max = 1.5;
  VaeFixture clamped(config);
  clamped.vae.zero_gradients();
  clamped.vae.elbo(clamped.states, clamped.actions, clamped.elbo_noise, true);
  const Vector everything_clamped = clamped.vae.gradients();
  const auto clamped_loss = [&] {
    return clamped.vae.elbo(clamped.states, clamped.actions, clamped.elbo_noise, false).loss;
  };
  EXPECT_LT(max_gradient_error(clamped.vae.parameters(), everything_clamped, clamped_loss),
            kTolerance);
}

TEST(VaeGradient, LogDensityMatchesFiniteDifferences) {
  VaeFixture f(small_vae_config());
  Vector coefficient = random_matrix(f.rng, f.batch, 1);
  Vector log_p;
  f.vae.zero_gradients();
  f.vae.log_density(f.states, f.actions, f.density_noise, f.samples, log_p);
  f.vae.log_density_backward(coefficient);
  const Vector analytic = f.vae.gradients();
  const auto loss = [&] {
    f.vae.log_density(f.states, f.actions, f.density_noise, f.samples, log_p);
    return coefficient.dot(log_p);
  };
  EXPECT_LT(max_gradient_error(f.vae.parameters(), analytic, loss), kTolerance);
}

TEST(VaeGradient, AdeMatchesFiniteDifferences) {
  // small parameters keep log p in the range where sigmoid(exp(.)) has a gradient
  VaeFixture f(small_vae_config(), 0.5);
  const auto ade = [&](bool gradient) {
    return f.vae.ade(f.other_states, f.other_actions, f.other_noise, f.states, f.actions,
                     f.density_noise, f.samples, 1.3, gradient);
  };
  f.vae.zero_gradients();
  ade(true);
  const Vector analytic = f.vae.gradients();
  EXPECT_GT(analytic.norm(), 1e-8);
  EXPECT_LT(max_gradient_error(f.vae.parameters(), analytic, [&] { return ade(false); }),
            kTolerance);
}

}  // namespace
}  // namespace adr_imitation::core
