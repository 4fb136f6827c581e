// The trust region's pieces against hand-computed values, and the held-out choice of its scale
// on two problems where P* extrapolates rightly and wrongly.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "adr_imitation/core/trainer.h"
#include "adr_imitation/core/trust_region.h"

namespace adr_imitation::core {
namespace {

TEST(TrustRegion, GroupsAreEpisodesOrSegmentsOfTheOnlyEpisode) {
  EXPECT_EQ(demonstration_groups({4, 4, 9, 9, 9}, 5), (std::vector<std::int64_t>{4, 4, 9, 9, 9}));
  // one episode of 10 samples in 5 segments of 2, in order
  EXPECT_EQ(demonstration_groups(std::vector<std::int64_t>(10, 3), 5),
            (std::vector<std::int64_t>{0, 0, 1, 1, 2, 2, 3, 3, 4, 4}));
  // 12 samples: segment k holds the samples k * 12 / 5 ... (sizes 3, 2, 3, 2, 2)
  EXPECT_EQ(demonstration_groups(std::vector<std::int64_t>(12, 0), 5),
            (std::vector<std::int64_t>{0, 0, 0, 1, 1, 2, 2, 2, 3, 3, 4, 4}));
  // too short for 5 segments of 2, or segments = 1: every sample its own group
  EXPECT_EQ(demonstration_groups(std::vector<std::int64_t>(9, 0), 5),
            (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(demonstration_groups(std::vector<std::int64_t>(4, 0), 1),
            (std::vector<std::int64_t>{0, 1, 2, 3}));
}

TEST(TrustRegion, DistancesSkipTheOwnGroupAndTheSpreadIsTheirNinetiethPercentile) {
  Eigen::MatrixXf points(2, 4);
  points << 0, 1, 0, 10,  //
      0, 0, 2, 0;
  const Eigen::VectorXd nearest = nearest_distances(points, points);
  EXPECT_EQ(nearest, Eigen::VectorXd::Zero(4));  // exact zeros, not the expansion's rounding
  const std::vector<std::int64_t> groups = {0, 0, 1, 1};
  const Eigen::VectorXd others = nearest_distances(points, points, &groups, &groups);
  // (0,0) -> (0,2): 2; (1,0) -> (0,2): sqrt 5; (0,2) -> (0,0): 2; (10,0) -> (1,0): 9
  EXPECT_NEAR(others(0), 2.0, 1e-6);
  EXPECT_NEAR(others(1), std::sqrt(5.0), 1e-6);
  EXPECT_NEAR(others(2), 2.0, 1e-6);
  EXPECT_NEAR(others(3), 9.0, 1e-6);
  // 90th percentile of {2, 2, 2.236, 9} by linear interpolation: 2.236 + 0.7 * (9 - 2.236)
  EXPECT_NEAR(demonstration_spread(points, groups), std::sqrt(5.0) + 0.7 * (9.0 - std::sqrt(5.0)),
              1e-5);
  const std::vector<std::int64_t> one_group = {0, 0, 0, 0};
  EXPECT_TRUE(std::isinf(nearest_distances(points, points, &one_group, &one_group)(0)));
  EXPECT_EQ(demonstration_spread(points, one_group), 1.0);
  const Eigen::VectorXd trust = trust_of(Eigen::Vector2d(0.0, 2.0), 2.0);
  EXPECT_DOUBLE_EQ(trust(0), 1.0);
  EXPECT_DOUBLE_EQ(trust(1), std::exp(-0.5));
}

TEST(TrustRegion, WeightedNeighboursPredictTheActionTheWeightsFavour) {
  Eigen::MatrixXf candidates(1, 5), queries(1, 2);
  candidates << 0.0f, 0.1f, 0.2f, 5.0f, 5.1f;
  queries << 0.05f, 5.04f;
  const Eigen::MatrixXi neighbours = nearest_neighbours(queries, candidates, 2);
  EXPECT_EQ(neighbours.col(0), Eigen::Vector2i(0, 1));  // 0.05 from both: ties by index
  EXPECT_EQ(neighbours.col(1), Eigen::Vector2i(3, 4));
  Eigen::MatrixXf actions(1, 5), query_actions(1, 2);
  actions << 1.0f, -1.0f, 0.0f, 2.0f, 4.0f;
  query_actions << 1.0f, 4.0f;
  // uniform: predictions 0 and 3, errors 1 and 1
  EXPECT_NEAR(
      weighted_neighbour_error(neighbours, query_actions, actions, Eigen::VectorXd::Ones(5)), 1.0,
      1e-12);
  // weights 3:1 towards the right actions: predictions 0.5 and 3.5, errors 0.25 each
  Eigen::VectorXd weights(5);
  weights << 3.0, 1.0, 7.0, 1.0, 3.0;
  EXPECT_NEAR(weighted_neighbour_error(neighbours, query_actions, actions, weights), 0.25, 1e-12);
  // all-zero weights around a query: its neighbours' plain mean
  weights << 0.0, 0.0, 1.0, 0.0, 1.0;
  EXPECT_NEAR(weighted_neighbour_error(neighbours, query_actions, actions, weights),
              (1.0 + 0.0) / 2.0, 1e-12);
}

// Two demonstration episodes on s in [0, 1] and [2, 3]; auxiliary episodes over [0, 3] act
// +0.5 or -0.5 at random. When the expert acts +0.5 everywhere, P* of the first episode alone
// extrapolates rightly to the second one's states, and trusting it there pays: the held-out
// check picks a wide region. When the expert acts -0.5 on [2, 3], the same extrapolation is
// wrong and the check keeps the region tight.
Dataset two_demonstrations(bool consistent_expert) {
  Dataset data;
  const int per_episode = 100, auxiliary_episodes = 6;
  const int total = (2 + auxiliary_episodes) * per_episode;
  data.observations.resize(1, total);
  data.actions.resize(1, total);
  int i = 0;
  for (int episode = 0; episode < 2 + auxiliary_episodes; ++episode) {
    for (int k = 0; k < per_episode; ++k, ++i) {
      double state = 0.0, action = 0.0;
      if (episode < 2) {
        state = 2.0 * episode + k / static_cast<double>(per_episode);
        action = consistent_expert || episode == 0 ? 0.5 : -0.5;
      } else {
        state = 3.0 * k / static_cast<double>(per_episode);
        // a fixed pseudo-random choice of the sign
        action = std::sin(12.9898 * i) > 0.0 ? 0.5 : -0.5;
      }
      data.observations(0, i) = state;
      data.actions(0, i) = action + 0.02 * std::sin(1.7 * i);
      data.episode_ids.push_back(episode);
      data.sources.push_back(episode < 2 ? Source::kDemonstration : Source::kSuboptimal);
    }
  }
  return data;
}

TEST(TrustRegion, HeldOutDemonstrationsChooseTheScale) {
  TrainerConfig config = TrainerConfig::quick();
  config.vae_steps = 400;
  config.policy_steps = 10;
  EXPECT_EQ(config.weight_support_held_out_episodes, 1);  // the default: one demonstration
  config.weight_support_held_out_episodes = 2;
  const auto chosen = [&](bool consistent) {
    const TrainingResult result = train(two_demonstrations(consistent), config);
    EXPECT_TRUE(result.ok()) << result.message;
    const auto& errors = result.weights.held_out_errors;
    EXPECT_EQ(errors.size(), trust_scale_candidates().size() + 1);
    for (const auto& [scale, error] : errors)
      std::printf("  %s expert: scale %g error %.4f\n", consistent ? "consistent" : "switching",
                  scale, error);
    return result.weights.trust_scale;
  };
  EXPECT_GE(chosen(true), 2.0);
  EXPECT_LE(chosen(false), 0.5);
  // without the held-out check, the configured scale
  config.weight_support_held_out_episodes = 1;  // two episodes: the configured scale
  config.weight_support_scale = 1.5;
  const TrainingResult fixed = train(two_demonstrations(true), config);
  ASSERT_TRUE(fixed.ok()) << fixed.message;
  EXPECT_EQ(fixed.weights.trust_scale, 1.5);
  EXPECT_TRUE(fixed.weights.held_out_errors.empty());
}

TEST(TrustRegion, TooFewDemonstrationSamplesFallBackToTheConfiguredScale) {
  Dataset data = two_demonstrations(true);
  // keep 10 samples of the first demonstration and 5 of the second
  Dataset small;
  std::vector<std::int64_t> keep;
  for (std::int64_t i = 0; i < data.size(); ++i) {
    const bool demo = data.sources[i] == Source::kDemonstration;
    if (!demo || (i < 100 && i % 10 == 0) || (i >= 100 && i < 200 && i % 20 == 0))
      keep.push_back(i);
  }
  small.observations.resize(1, static_cast<Eigen::Index>(keep.size()));
  small.actions.resize(1, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t k = 0; k < keep.size(); ++k) {
    small.observations(0, k) = data.observations(0, keep[k]);
    small.actions(0, k) = data.actions(0, keep[k]);
    small.episode_ids.push_back(data.episode_ids[keep[k]]);
    small.sources.push_back(data.sources[keep[k]]);
  }
  TrainerConfig config = TrainerConfig::quick();
  config.vae_steps = 100;
  config.policy_steps = 10;
  config.weight_support_held_out_episodes = 2;
  const TrainingResult result = train(small, config);
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_EQ(result.weights.trust_scale, config.weight_support_scale);
  ASSERT_FALSE(result.warnings.empty());
  EXPECT_EQ(result.warnings.back(),
            "the trust region's scale was not chosen on held-out demonstrations (5 held out, 10 "
            "kept; 8 of each needed): weight_support_scale 2 is used");
  config.weight_temperature = 0.0;
  const TrainingResult both = train(small, config);
  ASSERT_TRUE(both.ok()) << both.message;
  EXPECT_EQ(both.weights.temperature, 1.0);
  ASSERT_FALSE(both.warnings.empty());
  EXPECT_EQ(both.warnings.back(),
            "the trust region's scale and the weights' temperature were not chosen on held-out "
            "demonstrations (5 held out, 10 kept; 8 of each needed): weight_support_scale 2 and "
            "temperature 1 are used");
  config.weight_support_held_out_episodes = -1;
  EXPECT_EQ(train(small, config).message,
            "invalid training config: weight_support_held_out_episodes must be >= 0");
}

// weight_temperature 0: the temperature is chosen on held-out demonstrations with any number of
// demonstration episodes, together with the scale where that is chosen too; the chosen pair
// has the smallest held-out error, and the errors name every candidate after uniform weights.
TEST(TrustRegion, HeldOutDemonstrationsChooseTheTemperature) {
  TrainerConfig config = TrainerConfig::quick();
  config.vae_steps = 400;
  config.policy_steps = 10;
  config.weight_temperature = 0.0;
  for (int held_out_episodes : {1, 2}) {  // two episodes: the scale fixed, then chosen too
    config.weight_support_held_out_episodes = held_out_episodes;
    const TrainingResult result = train(two_demonstrations(true), config);
    ASSERT_TRUE(result.ok()) << result.message;
    const auto& errors = result.weights.temperature_errors;
    ASSERT_EQ(errors.size(), weight_temperature_candidates().size() + 1);
    EXPECT_EQ(errors.front().first, 0.0);  // uniform weights first
    double best = errors[1].second, best_temperature = errors[1].first;
    for (std::size_t k = 1; k < errors.size(); ++k) {
      EXPECT_EQ(errors[k].first, weight_temperature_candidates()[k - 1]);
      if (errors[k].second < best) {
        best = errors[k].second;
        best_temperature = errors[k].first;
      }
    }
    EXPECT_EQ(result.weights.temperature, best_temperature);
    EXPECT_EQ(result.weights.held_out_errors.empty(), held_out_episodes == 1);
    if (held_out_episodes == 1)
      EXPECT_EQ(result.weights.trust_scale, config.weight_support_scale);
    bool trained_validation = false;
    for (const PhaseMetrics& phase : result.phases)
      trained_validation = trained_validation || phase.phase == "vae_validation";
    EXPECT_TRUE(trained_validation);
  }
  // a fixed temperature is reported as such, and no check runs for it
  config.weight_temperature = 3.0;
  config.weight_support_held_out_episodes = 1;
  const TrainingResult fixed = train(two_demonstrations(true), config);
  ASSERT_TRUE(fixed.ok()) << fixed.message;
  EXPECT_EQ(fixed.weights.temperature, 3.0);
  EXPECT_TRUE(fixed.weights.temperature_errors.empty());
  config.weight_temperature = -1.0;
  EXPECT_EQ(train(two_demonstrations(true), config).message,
            "invalid training config: weight_temperature must be >= 0 (0 = chosen on held-out "
            "demonstrations; got -1)");
}

}  // namespace
}  // namespace adr_imitation::core
