// Dataset validation messages, the normaliser and the summary statistics of the tools.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "adr_imitation/core/dataset.h"
#include "adr_imitation/core/statistics.h"
#include "adr_imitation/core/weighting.h"

namespace adr_imitation::core {
namespace {

Dataset tiny_dataset() {
  Dataset d;
  d.observations.resize(2, 4);
  d.observations << 0.0, 1.0, 2.0, 3.0, 5.0, 4.0, 3.0, 1.0;
  d.actions.resize(1, 4);
  d.actions << -1.0, 0.0, 0.5, 1.0;
  d.episode_ids = {0, 0, 1, 1};
  d.sources = {Source::kDemonstration, Source::kDemonstration, Source::kSuboptimal,
               Source::kSuboptimal};
  d.rewards = {1.0, 2.0, -1.0, 0.5};
  return d;
}

TEST(Validation, AcceptsAGoodDataset) {
  const ValidationReport report = validate(tiny_dataset());
  EXPECT_TRUE(report.ok()) << report.to_string();
  EXPECT_TRUE(report.warnings.empty());
}

TEST(Validation, EmptyDataset) {
  const ValidationReport report = validate(Dataset{});
  ASSERT_EQ(report.errors.size(), 1u);
  EXPECT_EQ(report.errors[0], "dataset is empty: no samples");
}

TEST(Validation, NoDemonstrations) {
  Dataset d = tiny_dataset();
  d.sources.assign(4, Source::kSuboptimal);
  const ValidationReport report = validate(d);
  ASSERT_EQ(report.errors.size(), 1u);
  EXPECT_EQ(report.errors[0], "no demonstration samples: the expert set D* is empty");
}

TEST(Validation, MismatchedLengths) {
  Dataset d = tiny_dataset();
  d.actions.resize(1, 3);
  d.episode_ids.pop_back();
  const ValidationReport report = validate(d);
  ASSERT_EQ(report.errors.size(), 2u);
  EXPECT_EQ(report.errors[0], "mismatched dimensions: 4 observations but 3 actions");
  EXPECT_EQ(report.errors[1], "mismatched dimensions: 4 observations but 3 episode ids");
}

TEST(Validation, NonFiniteValuesNameSampleDimensionAndEpisode) {
  Dataset d = tiny_dataset();
  d.observations(1, 2) = std::numeric_limits<double>::quiet_NaN();
  d.observations(0, 3) = std::numeric_limits<double>::infinity();
  d.actions(0, 1) = -std::numeric_limits<double>::infinity();
  const ValidationReport report = validate(d);
  ASSERT_EQ(report.errors.size(), 2u);
  EXPECT_EQ(report.errors[0],
            "2 non-finite observation value(s); first: observation sample 2 dimension 1 "
            "(episode 1) is nan");
  EXPECT_EQ(report.errors[1],
            "1 non-finite action value(s); first: action sample 1 dimension 0 (episode 0) is "
            "-inf");
}

TEST(Validation, AbsurdMagnitudes) {
  Dataset d = tiny_dataset();
  d.actions(0, 3) = 3e7;
  const ValidationReport report = validate(d);
  ASSERT_EQ(report.errors.size(), 1u);
  EXPECT_EQ(report.errors[0],
            "1 action value(s) with magnitude above 1e+06; first: action sample 3 dimension 0 "
            "(episode 1) is 3e+07");
}

TEST(Validation, NonFiniteReward) {
  Dataset d = tiny_dataset();
  d.rewards[2] = std::nan("");
  const ValidationReport report = validate(d);
  ASSERT_EQ(report.errors.size(), 1u);
  EXPECT_EQ(report.errors[0], "reward of sample 2 (episode 1) is nan");
}

TEST(Validation, ConstantDimensionIsAWarning) {
  Dataset d = tiny_dataset();
  d.observations.row(0).setConstant(2.5);
  const ValidationReport report = validate(d);
  EXPECT_TRUE(report.ok());
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_EQ(report.warnings[0],
            "observation dimension 0 is constant (2.5); it carries no information");
}

TEST(Normalizer, StandardisesStatesAndMapsActionsIntoTheUnitBox) {
  Dataset d = tiny_dataset();
  std::vector<std::string> warnings;
  const Normalizer n = Normalizer::fit(d, 0.0, &warnings);
  EXPECT_TRUE(warnings.empty());
  const Eigen::MatrixXf states = n.normalize_states(d.observations);
  EXPECT_NEAR(states.row(0).mean(), 0.0, 1e-6);
  EXPECT_NEAR(std::sqrt(states.row(0).squaredNorm() / 4.0), 1.0, 1e-6);
  const Eigen::MatrixXf actions = n.normalize_actions(d.actions);
  EXPECT_FLOAT_EQ(actions(0, 0), -1.0f);
  EXPECT_FLOAT_EQ(actions(0, 3), 1.0f);

  d.observations.row(1).setConstant(7.0);
  const Normalizer constant = Normalizer::fit(d, 0.05, &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], "normaliser: observation dimension 1 is constant; its scale is set to 1");
  EXPECT_DOUBLE_EQ(constant.state_scale(1), 1.0);
  EXPECT_DOUBLE_EQ(constant.action_scale(0), 1.0 * 1.05);
}

TEST(Summary, CountsEpisodesAndReturns) {
  const DatasetSummary summary = summarize(tiny_dataset());
  EXPECT_EQ(summary.samples, 4);
  EXPECT_EQ(summary.demonstration_samples, 2);
  EXPECT_EQ(summary.episodes, 2);
  EXPECT_EQ(summary.demonstration_episodes, 1);
  EXPECT_DOUBLE_EQ(summary.mean_demonstration_return, 3.0);
  EXPECT_DOUBLE_EQ(summary.mean_suboptimal_return, -0.5);
}

TEST(Weights, StableClippedIsBoundedAndExponentialSelfNormalised) {
  Eigen::VectorXd ratio(5);
  ratio << -3.0, 0.0, 1.0, 4.0, 50.0;
  bool degenerate = true;
  const Eigen::VectorXd clipped =
      stable_weights(ratio, WeightMode::kStableClipped, 10.0, 1.0, &degenerate);
  EXPECT_FALSE(degenerate);
  EXPECT_EQ(clipped, (Eigen::VectorXd(5) << 0.0, 0.0, 1.0, 4.0, 10.0).finished());
  const Eigen::VectorXd exponential =
      stable_weights(ratio, WeightMode::kStableExponential, 1e9, 2.0, nullptr);
  EXPECT_NEAR(exponential.mean(), 1.0, 1e-12);
  EXPECT_NEAR(exponential(3) / exponential(2), std::exp(1.5), 1e-9);
  const Eigen::VectorXd all_negative = stable_weights(
      -ratio.cwiseAbs().array() - 1.0, WeightMode::kStableClipped, 10.0, 1.0, &degenerate);
  EXPECT_TRUE(degenerate);
  EXPECT_EQ(all_negative, Eigen::VectorXd::Ones(5));
}

TEST(Weights, ExponentialNormalisationUsesTheShares) {
  // the last sample is an extrapolation the shares do not trust: it must not shrink the others
  Eigen::VectorXd ratio(4);
  ratio << 0.0, 1.0, 2.0, 40.0;
  Eigen::VectorXd shares(4);
  shares << 1.0, 1.0, 0.5, 0.0;
  const Eigen::VectorXd weights =
      stable_weights(ratio, WeightMode::kStableExponential, 10.0, 1.0, nullptr, shares);
  const double share_mean = (1.0 * std::exp(0.0) + 1.0 * std::exp(1.0) + 0.5 * std::exp(2.0)) / 2.5;
  EXPECT_NEAR(weights(0), 1.0 / share_mean, 1e-12);
  EXPECT_NEAR(weights(1), std::exp(1.0) / share_mean, 1e-12);
  EXPECT_NEAR(weights(2), std::exp(2.0) / share_mean, 1e-12);
  EXPECT_DOUBLE_EQ(weights(3), 10.0);  // clipped, finite
  // uniform shares give the plain self-normalisation
  const Eigen::VectorXd uniform = stable_weights(ratio.head(3), WeightMode::kStableExponential, 1e9,
                                                 1.0, nullptr, Eigen::VectorXd::Ones(3));
  EXPECT_NEAR(uniform.mean(), 1.0, 1e-12);
  // without the shares the extrapolated sample dominates the mean and crushes the rest
  const Eigen::VectorXd unshared =
      stable_weights(ratio, WeightMode::kStableExponential, 10.0, 1.0, nullptr);
  EXPECT_LT(unshared(2), 1e-10);
}

TEST(Weights, BoundKeepsTheMeanAndNoWeightAboveIt) {
  Eigen::VectorXd weights(5);
  weights << 6.0, 1.0, 1.0, 0.5, 1.5;  // mean 2: bound_weights does not need mean 1
  double at_bound = -1.0;
  const Eigen::VectorXd bounded = bound_weights(weights, 2.0, &at_bound);
  // k = 1 at the bound: 2 + c (1 + 1 + 0.5 + 1.5) = 5 -> c = 0.75, and 0.75 * 1.5 <= 2
  const Eigen::VectorXd expected = (Eigen::VectorXd(5) << 2.0, 0.75, 0.75, 0.375, 1.125).finished();
  EXPECT_LT((bounded - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(bounded.mean(), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(at_bound, 0.2);
  // a weight already below the bound everywhere: only normalised
  const Eigen::VectorXd mild = bound_weights(weights, 100.0, &at_bound);
  EXPECT_LT((mild - weights / 2.0).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_DOUBLE_EQ(at_bound, 0.0);
  // fewer than n / bound positive weights cannot reach mean 1: each is at the bound
  const Eigen::VectorXd sparse =
      bound_weights((Eigen::VectorXd(4) << 0.0, 3.0, 0.0, 0.0).finished(), 2.0, &at_bound);
  EXPECT_EQ(sparse, (Eigen::VectorXd(4) << 0.0, 2.0, 0.0, 0.0).finished());
  EXPECT_DOUBLE_EQ(at_bound, 0.25);
}

// A pathological ratio (one sample 1e4 above the rest, as a density model that memorised one
// demonstration step gives): normalising after a clip pushed that sample straight back to most
// of the weight. The bound holds on the final weights, their mean stays 1, and the share
// reported at the bound is the share of samples whose weight equals it.
TEST(Weights, RegressionWeightsHoldTheirBoundWithAPathologicalRatio) {
  const Eigen::Index n = 200;
  Eigen::VectorXd ratio(n), trust(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    ratio(i) = std::sin(0.37 * static_cast<double>(i));
    trust(i) = i % 3 == 0 ? 0.0 : 1.0;
  }
  ratio(7) = 1e4;
  ratio(11) = 50.0;
  for (WeightMode mode : {WeightMode::kStableExponential, WeightMode::kStableClipped}) {
    for (double bound : {1.5, 10.0}) {
      double at_bound = -1.0;
      const Eigen::VectorXd weights = regression_weights(ratio, mode, bound, 1.0, 0.0, trust, true,
                                                         nullptr, nullptr, &at_bound);
      ASSERT_TRUE(weights.allFinite());
      EXPECT_LE(weights.maxCoeff(), bound) << weight_mode_name(mode);
      EXPECT_NEAR(weights.mean(), 1.0, 1e-12) << weight_mode_name(mode);
      const double share =
          static_cast<double>((weights.array() >= bound).count()) / static_cast<double>(n);
      EXPECT_DOUBLE_EQ(at_bound, share);
      EXPECT_GT(at_bound, 0.0);  // the pathological samples are at it
      EXPECT_LE(weights(7) / weights.sum(), bound / static_cast<double>(n) + 1e-15);
    }
  }
}

TEST(Weights, SeparationAucAndStatistics) {
  Eigen::VectorXd scores(4);
  scores << 3.0, 2.0, 2.0, 0.0;
  const std::vector<Source> sources = {Source::kDemonstration, Source::kDemonstration,
                                       Source::kSuboptimal, Source::kSuboptimal};
  // pairs (demo > sub): (3>2), (3>0), (2=2 -> 1/2), (2>0): 3.5 of 4
  EXPECT_DOUBLE_EQ(separation_auc(scores, sources), 0.875);
  const WeightStatistics stats = weight_statistics(scores, sources, 0.0, 3.0);
  EXPECT_DOUBLE_EQ(stats.mean, 1.75);
  EXPECT_DOUBLE_EQ(stats.fraction_clipped_low, 0.25);
  EXPECT_DOUBLE_EQ(stats.fraction_clipped_high, 0.25);
  EXPECT_DOUBLE_EQ(stats.demonstration_mean, 2.5);
  EXPECT_DOUBLE_EQ(stats.suboptimal_mean, 1.0);
}

TEST(Statistics, MeanAndPopulationStandardDeviation) {
  const MeanStd four = mean_and_std({1.0, 2.0, 3.0, 4.0});
  EXPECT_DOUBLE_EQ(four.mean, 2.5);
  EXPECT_DOUBLE_EQ(four.std, std::sqrt(1.25));  // divides by n, not n - 1
  const MeanStd one = mean_and_std({-7.0});
  EXPECT_DOUBLE_EQ(one.mean, -7.0);
  EXPECT_DOUBLE_EQ(one.std, 0.0);
  const MeanStd empty = mean_and_std({});
  EXPECT_TRUE(std::isnan(empty.mean));
  EXPECT_TRUE(std::isnan(empty.std));
  const MeanStd failed = mean_and_std({1.0, std::numeric_limits<double>::quiet_NaN()});
  EXPECT_TRUE(std::isnan(failed.mean));
}

}  // namespace
}  // namespace adr_imitation::core
