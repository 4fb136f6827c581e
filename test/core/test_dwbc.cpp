// DWBC, the discriminator-weighted BC peer: its discriminator risk and gradients against
// finite differences, its policy weights and the reported per-sample weights against their
// closed form, and the whole method on the synthetic problem against behaviour cloning.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "adr_imitation/core/dwbc.h"
#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/core/trainer.h"
#include "gradient_check.h"
#include "synthetic_error.h"

namespace adr_imitation::core {
namespace {

using testing::policy_error;

// R of the logits, written out from its definition (softplus(x) = log(1 + e^x))
double risk_by_definition(const Eigen::VectorXf& demo, const Eigen::VectorXf& all, double eta) {
  const auto softplus = [](double x) { return std::log1p(std::exp(x)); };
  double positive = 0, demo_negative = 0, all_negative = 0;
  for (float z : demo) {
    positive += softplus(-z) / demo.size();
    demo_negative += softplus(z) / demo.size();
  }
  for (float z : all)
    all_negative += softplus(z) / all.size();
  return positive + std::max(0.0, all_negative - eta * demo_negative) / eta;
}

// dR/dlogits against central differences of R, in float logits
void check_risk_gradient(const Eigen::VectorXf& demo, const Eigen::VectorXf& all, double eta) {
  Eigen::VectorXf demo_gradient, all_gradient;
  const double risk = dwbc_discriminator_risk(demo, all, eta, &demo_gradient, &all_gradient);
  EXPECT_NEAR(risk, risk_by_definition(demo, all, eta), 1e-9);
  Eigen::VectorXd point(demo.size() + all.size()), analytic(point.size());
  point << demo.cast<double>(), all.cast<double>();
  analytic << demo_gradient.cast<double>(), all_gradient.cast<double>();
  const auto loss = [&] {
    const Eigen::VectorXf d = point.head(demo.size()).cast<float>();
    const Eigen::VectorXf a = point.tail(all.size()).cast<float>();
    return dwbc_discriminator_risk(d, a, eta, nullptr, nullptr);
  };
  EXPECT_LT(testing::max_gradient_error(point, analytic, loss, 1e-3), 1e-3);
}

TEST(Dwbc, DiscriminatorRiskGradientMatchesFiniteDifferences) {
  Eigen::VectorXf demo(4), all(6);
  demo << 0.3f, -1.2f, 2.0f, 0.1f;
  all << -0.5f, 1.5f, -2.0f, 0.7f, 0.0f, -1.0f;
  check_risk_gradient(demo, all, 0.5);  // unlabelled part positive: both parts count
  // unlabelled part below zero (the demonstrations look more "negative" than the whole data):
  // R keeps only the positive part, and the step raises the unlabelled part instead
  Eigen::VectorXf high_demo = Eigen::VectorXf::Constant(4, 3.0f);
  Eigen::VectorXf low_all = Eigen::VectorXf::Constant(6, -3.0f);
  Eigen::VectorXf demo_gradient, all_gradient;
  const double risk =
      dwbc_discriminator_risk(high_demo, low_all, 0.9, &demo_gradient, &all_gradient);
  EXPECT_NEAR(risk, risk_by_definition(high_demo, low_all, 0.9), 1e-9);
  EXPECT_NEAR(risk, std::log1p(std::exp(-3.0)), 1e-6);
  for (int i = 0; i < 6; ++i)  // -dN/dz / eta for the unlabelled logits
    EXPECT_NEAR(all_gradient(i), -sigmoid(-3.0) / (0.9 * 6), 1e-6);
  for (int i = 0; i < 4; ++i)  // +eta d softplus(z)/dz / (eta n) for the demonstrations'
    EXPECT_NEAR(demo_gradient(i), sigmoid(3.0) / 4, 1e-6);
}

TEST(Dwbc, PolicyWeightsFollowTheClippedDiscriminator) {
  Eigen::VectorXf demo(3), all(3), demo_weights, all_weights;
  demo << 0.0f, 10.0f, -10.0f;  // d = 0.5, clipped to 0.9, clipped to 0.1 (alpha 7.5, eta 0.5)
  all << 0.0f, 10.0f, std::log(0.25f / 0.75f);  // d = 0.5, 0.9, 0.25
  dwbc_policy_weights(demo, all, 7.5, 0.5, &demo_weights, &all_weights);
  EXPECT_NEAR(demo_weights(0), 6.5 - 0.5 / 0.25, 1e-5);
  EXPECT_NEAR(demo_weights(1), 6.5 - 0.5 / (0.9 * 0.1), 1e-4);
  EXPECT_NEAR(demo_weights(2), 6.5 - 0.5 / (0.1 * 0.9), 1e-4);
  EXPECT_NEAR(all_weights(0), 1.0, 1e-5);        // d / (1 - d) at d = 0.5
  EXPECT_NEAR(all_weights(1), 0.9 / 0.1, 1e-4);  // clipped at 0.9
  EXPECT_EQ(all_weights(2), 0.0f);               // d < 0.5: taken for non-expert, left out
}

TEST(Dwbc, SampleWeightsAreEachSamplesShareOfThePolicyLoss) {
  // two demonstrations, two auxiliary samples: N / M = 2 (alpha 7.5, eta 0.5)
  Eigen::VectorXf logits(4);
  logits << 0.0f, 10.0f, 10.0f, -10.0f;  // d = 0.5, 0.9 (clipped), 0.9, 0.1
  const std::vector<Source> sources = {Source::kDemonstration, Source::kDemonstration,
                                       Source::kSuboptimal, Source::kSuboptimal};
  const double demo_half = 2.0 * (6.5 - 0.5 / 0.25) + 1.0;
  const double demo_sure = 2.0 * (6.5 - 0.5 / (0.9 * 0.1)) + 0.9 / 0.1;
  const double expert_like = 0.9 / 0.1, other = 0.0;
  const double mean = (demo_half + demo_sure + expert_like + other) / 4;
  const Eigen::VectorXd weights = dwbc_sample_weights(logits, sources, 7.5, 0.5);
  ASSERT_EQ(weights.size(), 4);
  EXPECT_NEAR(weights(0), demo_half / mean, 1e-4);
  EXPECT_NEAR(weights(1), demo_sure / mean, 1e-4);
  EXPECT_NEAR(weights(2), expert_like / mean, 1e-4);
  EXPECT_EQ(weights(3), other);
  EXPECT_NEAR(weights.mean(), 1.0, 1e-12);
}

// the weights of the final discriminator are reported like DemoDICE's, one per sample
TEST(Dwbc, TrainingReportsTheWeightsOfItsFinalDiscriminator) {
  SyntheticProblemConfig problem_config;
  problem_config.seed = 5;
  const SyntheticProblem problem = make_synthetic_problem(problem_config);
  TrainerConfig config = TrainerConfig::quick();
  config.algorithm = Algorithm::kDwbc;
  config.policy_steps = 300;
  const TrainingResult result = train(problem.dataset, config);
  ASSERT_TRUE(result.ok()) << result.message;
  ASSERT_TRUE(result.has_weight_statistics);
  ASSERT_EQ(result.sample_weights.size(), problem.dataset.size());
  EXPECT_NEAR(result.sample_weights.cast<double>().mean(), 1.0, 1e-4);
  EXPECT_GE(result.sample_weights.minCoeff(), 0.0f);
  EXPECT_EQ(result.weights.count, problem.dataset.size());
  EXPECT_NEAR(result.weights.mean, 1.0, 1e-4);
  // each demonstration carries its D* term besides the dataset term any sample can have
  EXPECT_GT(result.weights.demonstration_mean, result.weights.suboptimal_mean);
  EXPECT_GE(result.weights.separation_auc, 0.0);
  EXPECT_LE(result.weights.separation_auc, 1.0);
  EXPECT_GE(result.model.metric("weights/demonstration_mean", -1.0), 0.0);
}

TEST(Dwbc, DiscriminatorParameterGradientMatchesFiniteDifferences) {
  Rng rng(5);
  DwbcDiscriminator discriminator(2, 1, {6, 5}, 1e-3, rng);
  Eigen::MatrixXf inputs(4, 10);
  for (Eigen::Index i = 0; i < inputs.size(); ++i)
    inputs(i) = static_cast<float>(rng.uniform() * 2.0 - 1.0);
  Eigen::VectorXf demo_logits, all_logits;
  discriminator.risk_gradient(inputs, 4, 0.5, &demo_logits, &all_logits);
  const Eigen::VectorXd analytic = discriminator.gradients().cast<double>();
  Eigen::VectorXd point = discriminator.parameters().cast<double>();
  const auto loss = [&] {
    discriminator.parameters() = point.cast<float>();
    const Eigen::MatrixXf& logits = discriminator.network().forward(inputs);
    const Eigen::VectorXf demo = logits.row(0).head(4).transpose();
    const Eigen::VectorXf all = logits.row(0).tail(6).transpose();
    return dwbc_discriminator_risk(demo, all, 0.5, nullptr, nullptr);
  };
  EXPECT_LT(testing::max_gradient_error(point, analytic, loss, 1e-3), 2e-3);
}

TEST(Dwbc, DiscriminatorLearnsToTellTheDemonstrationsApart) {
  // demonstrations at +1 in the first input, the dataset half demonstrations, half at -1
  Rng rng(3);
  DwbcDiscriminator discriminator(1, 1, {16, 16}, 3e-3, rng);
  Eigen::MatrixXf inputs(3, 64);
  for (int k = 0; k < 64; ++k) {
    const bool demo_like = k < 32 || k % 2 == 0;
    inputs(0, k) = demo_like ? 1.0f : -1.0f;
    inputs(1, k) = static_cast<float>(rng.uniform() - 0.5);
    inputs(2, k) = 0.5f;
  }
  Eigen::VectorXf demo_logits, all_logits;
  const double first = discriminator.step(inputs, 32, 0.5, &demo_logits, &all_logits);
  double last = first;
  for (int step = 0; step < 300; ++step)
    last = discriminator.step(inputs, 32, 0.5, &demo_logits, &all_logits);
  EXPECT_LT(last, first);
  double demo_like = 0, other = 0;
  for (int k = 32; k < 64; ++k)
    (k % 2 == 0 ? demo_like : other) += sigmoid(all_logits(k - 32)) / 16;
  EXPECT_GT(demo_like, other + 0.3)
      << "d of demonstration-like samples " << demo_like << ", of the others " << other;
}

TEST(Dwbc, BeatsBehaviourCloningOnAllDataOnTheSyntheticProblem) {
  SyntheticProblemConfig problem_config;
  problem_config.seed = 7;
  const SyntheticProblem problem = make_synthetic_problem(problem_config);
  TrainerConfig config = TrainerConfig::quick();
  config.seed = 3;
  double errors[3];
  const Algorithm algorithms[3] = {Algorithm::kDwbc, Algorithm::kBcDemo, Algorithm::kBcAll};
  for (int k = 0; k < 3; ++k) {
    TrainerConfig variant = config;
    variant.algorithm = algorithms[k];
    errors[k] = policy_error(problem, variant);
    std::printf("  %-8s expert-action MSE %.4f\n", algorithm_name(algorithms[k]), errors[k]);
  }
  // the discriminator keeps the expert-like auxiliary samples and drops the rest: far below
  // BC on all the data, about as good as BC on the two clean demonstrations here
  EXPECT_LT(errors[0], 0.5 * errors[2]);
  EXPECT_LT(errors[0], 2.0 * errors[1]);
}

TEST(Dwbc, NeedsDemonstrationsAndValidParameters) {
  SyntheticProblemConfig problem_config;
  problem_config.demonstration_episodes = 0;
  const SyntheticProblem problem = make_synthetic_problem(problem_config);
  TrainerConfig config = TrainerConfig::quick();
  config.algorithm = Algorithm::kDwbc;
  const TrainingResult result = train(problem.dataset, config);
  EXPECT_FALSE(result.ok());
  EXPECT_NE(result.message.find("no demonstration samples"), std::string::npos) << result.message;
  config.dwbc_eta = 1.0;
  EXPECT_EQ(config.validate(),
            "dwbc_eta must be in (0, 1) (the demonstrations' share of the data; got 1)");
  config.dwbc_eta = 0.5;  // the paper's
  config.dwbc_alpha = 6.0;
  EXPECT_EQ(config.validate(), "dwbc_alpha must be > 1 + dwbc_eta / 0.09 = 6.55556 (got 6)");
}

}  // namespace
}  // namespace adr_imitation::core
