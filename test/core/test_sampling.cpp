// The trainer's minibatch samplers: uniform and weight-proportional draws, determinism, and the
// weighted_sampling training parameter.
#include <gtest/gtest.h>

#include <map>
#include <vector>

#include "adr_imitation/core/sampling.h"
#include "adr_imitation/core/trainer_config.h"

namespace adr_imitation::core {
namespace {

TEST(Sampling, WeightedDrawsFollowTheWeightsAndSkipZeroWeights) {
  // weights are indexed by sample; the pool holds samples 1, 2, 4, 5 (0 and 3 are not in it)
  Eigen::VectorXf weights(6);
  weights << 100.0f, 1.0f, 0.0f, 100.0f, 3.0f, 4.0f;
  const std::vector<std::int64_t> pool = {1, 2, 4, 5};
  WeightedBatchSampler sampler(pool, weights, 250, 7);
  std::map<std::int64_t, int> counts;
  const int batches = 800;  // 200k draws: binomial std of a share is at most 0.0012
  for (int b = 0; b < batches; ++b) {
    for (std::int64_t index : sampler.next())
      ++counts[index];
  }
  const double draws = 250.0 * batches;
  EXPECT_EQ(counts.count(0), 0u);
  EXPECT_EQ(counts.count(2), 0u);  // weight 0
  EXPECT_EQ(counts.count(3), 0u);
  EXPECT_NEAR(counts[1] / draws, 1.0 / 8.0, 0.006);
  EXPECT_NEAR(counts[4] / draws, 3.0 / 8.0, 0.006);
  EXPECT_NEAR(counts[5] / draws, 4.0 / 8.0, 0.006);
}

TEST(Sampling, UniformDrawsCoverThePoolEvenly) {
  const std::vector<std::int64_t> pool = {3, 9, 12, 20};
  BatchSampler sampler(pool, 100, 3);
  std::map<std::int64_t, int> counts;
  for (int b = 0; b < 1000; ++b) {
    for (std::int64_t index : sampler.next())
      ++counts[index];
  }
  ASSERT_EQ(counts.size(), 4u);
  for (std::int64_t index : pool)
    EXPECT_NEAR(counts[index] / 100000.0, 0.25, 0.006) << "index " << index;
}

TEST(Sampling, SameSeedGivesTheSameBatches) {
  Eigen::VectorXf weights = Eigen::VectorXf::LinSpaced(50, 0.0f, 2.0f);
  std::vector<std::int64_t> pool(50);
  for (int i = 0; i < 50; ++i)
    pool[i] = i;
  WeightedBatchSampler first(pool, weights, 32, 5), second(pool, weights, 32, 5),
      other(pool, weights, 32, 6);
  bool differs = false;
  for (int b = 0; b < 10; ++b) {
    const std::vector<std::int64_t> batch = first.next();
    EXPECT_EQ(batch, second.next());
    differs = differs || batch != other.next();
  }
  EXPECT_TRUE(differs);
}

TEST(Sampling, WeightedSamplingIsATrainingParameter) {
  TrainerConfig config;
  EXPECT_TRUE(config.weighted_sampling);
  EXPECT_FALSE(TrainerConfig::reference().weighted_sampling);
  EXPECT_EQ(config.set("weighted_sampling", "false"), "");
  EXPECT_FALSE(config.weighted_sampling);
  EXPECT_EQ(config.set("weighted_sampling", "1"), "");
  EXPECT_TRUE(config.weighted_sampling);
  EXPECT_EQ(config.set("weighted_sampling", "False"), "");  // YAML's spellings
  EXPECT_FALSE(config.weighted_sampling);
  EXPECT_EQ(config.set("weighted_sampling", "yes"), "");
  EXPECT_TRUE(config.weighted_sampling);
  EXPECT_EQ(config.set("weighted_sampling", "maybe"),
            "bad value 'maybe' for training parameter 'weighted_sampling'");
  EXPECT_TRUE(config.weighted_sampling);
}

}  // namespace
}  // namespace adr_imitation::core
