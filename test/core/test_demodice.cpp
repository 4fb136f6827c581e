// DemoDICE, the DICE-family peer: its discriminator and value losses and their gradients
// against finite differences, the value loss against its closed form, the weights, the
// transitions of a dataset, and the whole method on the synthetic problem against BC.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "adr_imitation/core/demodice.h"
#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/core/trainer.h"
#include "gradient_check.h"
#include "synthetic_error.h"

namespace adr_imitation::core {
namespace {

using testing::policy_error;

// entries uniform in [-scale / 2, scale / 2)
Eigen::MatrixXf random_matrix(Eigen::Index rows, Eigen::Index cols, Rng& rng, double scale = 2.0) {
  Eigen::MatrixXf values(rows, cols);
  for (Eigen::Index i = 0; i < values.size(); ++i)
    values(i) = static_cast<float>((rng.uniform() - 0.5) * scale);
  return values;
}
Eigen::VectorXf random_vector(Eigen::Index size, Rng& rng, double scale = 2.0) {
  return random_matrix(size, 1, rng, scale);
}

TEST(DemoDice, DiscriminatorLossIsLogisticAndItsGradientMatchesFiniteDifferences) {
  Eigen::VectorXf expert(3), all(5);
  expert << 0.4f, -1.0f, 2.5f;
  all << -0.5f, 1.5f, -2.0f, 0.0f, 3.0f;
  Eigen::VectorXf expert_gradient, all_gradient;
  const double loss = demodice_discriminator_loss(expert, all, &expert_gradient, &all_gradient);
  double by_definition = 0.0;
  for (float z : expert)
    by_definition += -std::log(1.0 / (1.0 + std::exp(-z))) / 3.0;
  for (float z : all)
    by_definition += -std::log(1.0 - 1.0 / (1.0 + std::exp(-z))) / 5.0;
  EXPECT_NEAR(loss, by_definition, 1e-6);
  Eigen::VectorXd point(8), analytic(8);
  point << expert.cast<double>(), all.cast<double>();
  analytic << expert_gradient.cast<double>(), all_gradient.cast<double>();
  const auto of_point = [&] {
    return demodice_discriminator_loss(point.head(3).cast<float>(), point.tail(5).cast<float>(),
                                       nullptr, nullptr);
  };
  EXPECT_LT(testing::max_gradient_error(point, analytic, of_point, 1e-3), 1e-3);
}

TEST(DemoDice, ValueLossGradientMatchesFiniteDifferences) {
  Rng rng(11);
  const Eigen::VectorXf initial = random_vector(4, rng), values = random_vector(6, rng);
  const Eigen::VectorXf next = random_vector(6, rng), rewards = random_vector(6, rng, 8.0);
  for (double alpha : {0.0, 0.05, 1.0}) {
    Eigen::VectorXf initial_gradient, value_gradient, next_gradient;
    demodice_value_loss(initial, values, next, rewards, 0.9, alpha, &initial_gradient,
                        &value_gradient, &next_gradient);
    Eigen::VectorXd point(16), analytic(16);
    point << initial.cast<double>(), values.cast<double>(), next.cast<double>();
    analytic << initial_gradient.cast<double>(), value_gradient.cast<double>(),
        next_gradient.cast<double>();
    const auto of_point = [&] {
      return demodice_value_loss(point.head(4).cast<float>(), point.segment(4, 6).cast<float>(),
                                 point.tail(6).cast<float>(), rewards, 0.9, alpha, nullptr, nullptr,
                                 nullptr);
    };
    EXPECT_LT(testing::max_gradient_error(point, analytic, of_point, 1e-3), 1e-3) << alpha;
  }
}

TEST(DemoDice, ValueLossMatchesItsClosedForm) {
  // a constant reward c and a constant nu = k: L = (1 - gamma) k + c - (1 - gamma) k = c
  for (float k : {-3.0f, 0.0f, 5.0f}) {
    const Eigen::VectorXf nu = Eigen::VectorXf::Constant(7, k);
    const Eigen::VectorXf rewards = Eigen::VectorXf::Constant(7, 1.5f);
    EXPECT_NEAR(
        demodice_value_loss(nu.head(3), nu, nu, rewards, 0.99, 0.05, nullptr, nullptr, nullptr),
        1.5, 1e-5)
        << k;
  }
  // two transitions, nu = 0: L = (1 + alpha) log((e^(r1 / (1 + alpha)) + e^(r2 / (1 + alpha))) / 2)
  Eigen::VectorXf zero = Eigen::VectorXf::Zero(2), rewards(2);
  rewards << 2.0f, -1.0f;
  const double alpha = 0.5;
  const double expected =
      (1 + alpha) * std::log((std::exp(2.0 / (1 + alpha)) + std::exp(-1.0 / (1 + alpha))) / 2);
  EXPECT_NEAR(demodice_value_loss(zero, zero, zero, rewards, 0.9, alpha, nullptr, nullptr, nullptr),
              expected, 1e-6);
  // no overflow where a naive exp would: rewards of 1000
  rewards << 1000.0f, 999.0f;
  const double large =
      demodice_value_loss(zero, zero, zero, rewards, 0.9, 0.0, nullptr, nullptr, nullptr);
  EXPECT_NEAR(large, 1000.0 + std::log((1.0 + std::exp(-1.0)) / 2.0), 1e-3);
}

TEST(DemoDice, WeightsAreTheNormalisedExponentialOfTheAdvantage) {
  Eigen::VectorXd advantages(4);
  advantages << 1.0, -2.0, 0.5, 3.0;
  const double alpha = 0.05;
  const Eigen::VectorXd weights = demodice_weights(advantages, alpha);
  EXPECT_NEAR(weights.mean(), 1.0, 1e-12);
  EXPECT_NEAR(weights(0) / weights(1), std::exp(3.0 / (1 + alpha)), 1e-9);
  EXPECT_GT(weights(3), weights(0));
  // an advantage far above the others takes all the weight, without overflow
  advantages(3) = 800.0;
  const Eigen::VectorXd peaked = demodice_weights(advantages, alpha);
  EXPECT_TRUE(peaked.allFinite());
  EXPECT_NEAR(peaked(3), 4.0, 1e-9);
  const Eigen::VectorXd equal = demodice_weights(Eigen::VectorXd::Constant(5, -7.0), alpha);
  EXPECT_NEAR((equal.array() - 1.0).abs().maxCoeff(), 0.0, 1e-12);
}

TEST(DemoDice, ValueNetworkParameterGradientMatchesFiniteDifferences) {
  Rng rng(4);
  ScalarNetwork value(3, {6, 5}, 1e-3, rng);
  const Eigen::MatrixXf states = random_matrix(3, 9, rng);
  const Eigen::VectorXf rewards = random_vector(3, rng, 4.0);
  // columns: 3 initial states, 3 states, their 3 next states
  const auto loss_and_gradient = [&](bool with_gradient) {
    const Eigen::VectorXf v = value.forward(states).row(0).transpose();
    Eigen::VectorXf g0, g, g_next;
    const double loss = demodice_value_loss(
        v.head(3), v.segment(3, 3), v.tail(3), rewards, 0.9, 0.05, with_gradient ? &g0 : nullptr,
        with_gradient ? &g : nullptr, with_gradient ? &g_next : nullptr);
    if (with_gradient) {
      Eigen::VectorXf output_gradient(9);
      output_gradient << g0, g, g_next;
      value.backward(output_gradient);
    }
    return loss;
  };
  loss_and_gradient(true);
  const Eigen::VectorXd analytic = value.gradients().cast<double>();
  Eigen::VectorXd point = value.parameters().cast<double>();
  const auto of_point = [&] {
    value.parameters() = point.cast<float>();
    return loss_and_gradient(false);
  };
  EXPECT_LT(testing::max_gradient_error(point, analytic, of_point, 1e-3), 2e-3);
  // evaluate() in chunks gives the batched outputs
  value.parameters() = point.cast<float>();
  const Eigen::VectorXd chunked = value.evaluate(states, 4);
  const Eigen::VectorXf whole = value.forward(states).row(0).transpose();
  EXPECT_LT((chunked - whole.cast<double>()).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(DemoDice, GradientPenaltyAndItsParameterGradientMatchFiniteDifferences) {
  Rng rng(8);
  ScalarNetwork network(3, {7, 6}, 1e-3, rng);
  const Eigen::MatrixXf points = random_matrix(3, 5, rng);
  // the penalty itself: the input gradient by central differences of the network's output
  const auto output_at = [&](const Eigen::MatrixXf& inputs) {
    return Eigen::VectorXf(network.forward(inputs).row(0).transpose());
  };
  double by_differences = 0.0;
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    Eigen::VectorXd gradient(3);
    for (int d = 0; d < 3; ++d) {
      Eigen::MatrixXf up = points.col(k), down = points.col(k);
      up(d) += 1e-3f;
      down(d) -= 1e-3f;
      gradient(d) = (output_at(up)(0) - output_at(down)(0)) / 2e-3;
    }
    by_differences += std::pow(gradient.norm() - 1.0, 2) / points.cols();
  }
  const double coefficient = 10.0;
  Eigen::VectorXf accumulated = Eigen::VectorXf::Constant(network.parameters().size(), 0.5f);
  const double penalty = relu_input_gradient_penalty(network.shape(), network.parameters().data(),
                                                     points, coefficient, accumulated.data());
  EXPECT_NEAR(penalty, by_differences, 1e-3);
  // its parameter gradient, added to what was there
  const Eigen::VectorXd analytic = accumulated.cast<double>().array() - 0.5;
  Eigen::VectorXd point = network.parameters().cast<double>();
  const auto of_point = [&] {
    const Eigen::VectorXf parameters = point.cast<float>();
    return coefficient * relu_input_gradient_penalty(network.shape(), parameters.data(), points,
                                                     coefficient, nullptr);
  };
  EXPECT_LT(testing::max_gradient_error(point, analytic, of_point, 1e-3), 5e-3);
  EXPECT_GT(analytic.cwiseAbs().maxCoeff(), 1e-2);  // not trivially zero
}

TEST(DemoDice, TransitionsFollowTheEpisodes) {
  const Transitions transitions = transitions_of({4, 4, 4, 9, 9, 2});
  EXPECT_EQ(transitions.next, (std::vector<std::int64_t>{1, 2, 2, 4, 4, 5}));
  EXPECT_EQ(transitions.initial, (std::vector<std::int64_t>{0, 3, 5}));
}

TEST(DemoDice, BeatsBehaviourCloningOnAllDataOnTheSyntheticProblem) {
  SyntheticProblemConfig problem_config;
  problem_config.seed = 7;
  const SyntheticProblem problem = make_synthetic_problem(problem_config);
  TrainerConfig config = TrainerConfig::quick();
  config.seed = 3;
  // the default step count: with fewer the discriminator still gives a share of the weight
  // to auxiliary samples near the demonstrations' states whatever their actions (1500 steps:
  // MSE 0.13); and no gradient penalty, which does the same here (below)
  config.demodice_steps = 5000;
  config.demodice_hidden = {64, 64};
  config.demodice_gradient_penalty = 0.0;
  TrainerConfig demodice = config;
  demodice.algorithm = Algorithm::kDemoDice;
  const TrainingResult result = train(problem.dataset, demodice);
  ASSERT_TRUE(result.ok()) << result.message;
  const PolicyRuntime runtime(result.model);
  double errors[3] = {
      expert_action_error(problem, [&](const double* s, double* a) { runtime.act(s, a); })};
  const Algorithm algorithms[3] = {Algorithm::kDemoDice, Algorithm::kBcDemo, Algorithm::kBcAll};
  for (int k = 1; k < 3; ++k) {
    TrainerConfig variant = config;
    variant.algorithm = algorithms[k];
    errors[k] = policy_error(problem, variant);
  }
  for (int k = 0; k < 3; ++k)
    std::printf("  %-8s expert-action MSE %.4f\n", algorithm_name(algorithms[k]), errors[k]);
  // the weights go almost all to the demonstrations (94 % of their sum; 4 % to the noisy
  // expert's auxiliary episodes): far below BC on all the data, about as good as BC on the two
  // clean demonstrations here
  EXPECT_LT(errors[0], 0.5 * errors[2]);
  EXPECT_LT(errors[0], 2.0 * errors[1]);
  // the weights favour the demonstrations
  ASSERT_TRUE(result.has_weight_statistics);
  std::printf("  demodice weights: demonstrations %.3f, auxiliary %.3f, max %.1f, auc %.3f\n",
              result.weights.demonstration_mean, result.weights.suboptimal_mean, result.weights.max,
              result.weights.separation_auc);
  EXPECT_GT(result.weights.demonstration_mean, result.weights.suboptimal_mean);
  EXPECT_GT(result.weights.separation_auc, 0.8);
  bool recorded = false;
  for (const LossRecord& record : result.history)
    recorded = recorded || record.phase == kPhaseDemoDice;
  EXPECT_TRUE(recorded) << "no loss history of the demodice phase";
  // the paper's gradient penalty keeps the reward smooth, so the weights spread over many
  // more samples (effective sample size measured: 2536 against 71 of 6100)
  TrainerConfig penalised = demodice;
  penalised.demodice_gradient_penalty = 10.0;
  const TrainingResult smooth = train(problem.dataset, penalised);
  ASSERT_TRUE(smooth.ok()) << smooth.message;
  const auto effective_size = [](const Eigen::VectorXf& w) {
    return static_cast<double>(w.sum() * w.sum() / w.squaredNorm());
  };
  std::printf("  effective sample size of the weights: %.0f without the penalty, %.0f with\n",
              effective_size(result.sample_weights), effective_size(smooth.sample_weights));
  EXPECT_GT(effective_size(smooth.sample_weights), 5.0 * effective_size(result.sample_weights));
}

TEST(DemoDice, NeedsDemonstrationsAndValidParameters) {
  SyntheticProblemConfig problem_config;
  problem_config.demonstration_episodes = 0;
  const SyntheticProblem problem = make_synthetic_problem(problem_config);
  TrainerConfig config = TrainerConfig::quick();
  config.algorithm = Algorithm::kDemoDice;
  const TrainingResult result = train(problem.dataset, config);
  EXPECT_FALSE(result.ok());
  EXPECT_NE(result.message.find("no demonstration samples"), std::string::npos) << result.message;
  config.demodice_gamma = 1.0;
  EXPECT_EQ(config.validate(), "demodice_gamma must be in (0, 1) (got 1)");
  config.demodice_gamma = 0.99;
  config.demodice_alpha = -0.5;
  EXPECT_EQ(config.validate(), "demodice_alpha must be >= 0 (got -0.5)");
  config.demodice_alpha = 0.05;
  config.demodice_steps = 0;
  EXPECT_EQ(config.validate(), "demodice_steps must be > 0 (got 0)");
  config.demodice_steps = 10;
  config.demodice_gradient_penalty = -1.0;
  EXPECT_EQ(config.validate(), "demodice_gradient_penalty must be >= 0 (got -1)");
  std::string error;
  EXPECT_TRUE(parse_algorithm("demodice", &config.algorithm));
  EXPECT_EQ(config.algorithm, Algorithm::kDemoDice);
}

}  // namespace
}  // namespace adr_imitation::core
