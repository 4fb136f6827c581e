// Datasets from simulator behaviours, CSV output and closed-loop evaluation of trained models.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "adr_imitation/core/trainer.h"
#include "adr_imitation/eval/experiment.h"
#include "adr_imitation/sim/builtin_tasks.h"

namespace adr_imitation::eval {
namespace {

std::unique_ptr<sim::Environment> pendulum() {
  auto loaded = sim::Environment::load(sim::builtin_task_path("pendulum"));
  EXPECT_TRUE(loaded.ok()) << loaded.error;
  return std::move(loaded.env);
}

TEST(TaskDataset, DemonstrationsAndAuxiliaryEpisodesAreTaggedAndComplete) {
  auto env = pendulum();
  core::Dataset dataset;
  std::string error;
  ASSERT_TRUE(make_task_dataset(*env, "medium_expert", 2, 4, 1, dataset, error)) << error;
  const int steps = env->max_episode_steps();
  EXPECT_EQ(dataset.size(), 6 * steps);
  EXPECT_EQ(dataset.indices_of(core::Source::kDemonstration).size(), 2u * steps);
  EXPECT_EQ(std::set<std::int64_t>(dataset.episode_ids.begin(), dataset.episode_ids.end()).size(),
            6u);
  EXPECT_EQ(dataset.rewards.size(), dataset.episode_ids.size());
  EXPECT_TRUE(core::validate(dataset).ok());
  // the same seed gives the same data, another seed other data
  core::Dataset again, other;
  ASSERT_TRUE(make_task_dataset(*env, "medium_expert", 2, 4, 1, again, error));
  ASSERT_TRUE(make_task_dataset(*env, "medium_expert", 2, 4, 2, other, error));
  EXPECT_EQ(dataset.observations, again.observations);
  EXPECT_NE(dataset.observations, other.observations);
}

TEST(TaskDataset, ImperfectRegimesChangeTheDemonstrationsOnly) {
  auto env = pendulum();
  core::Dataset noisy, imperfect;
  std::string error;
  ASSERT_TRUE(make_task_dataset(*env, "replay", 2, 3, 1, noisy, error)) << error;
  ASSERT_TRUE(make_task_dataset(*env, "imperfect_replay", 2, 3, 1, imperfect, error)) << error;
  ASSERT_EQ(noisy.size(), imperfect.size());
  const auto demo = noisy.indices_of(core::Source::kDemonstration);
  const auto aux = noisy.indices_of(core::Source::kSuboptimal);
  EXPECT_EQ(imperfect.indices_of(core::Source::kDemonstration), demo);
  // the same auxiliary episodes, other demonstrations (same initial states, other actions)
  for (const std::int64_t i : aux)
    ASSERT_EQ(noisy.actions.col(i), imperfect.actions.col(i)) << "auxiliary sample " << i;
  EXPECT_EQ(noisy.observations.col(demo.front()), imperfect.observations.col(demo.front()));
  double differing = 0;
  for (const std::int64_t i : demo)
    differing += (noisy.actions.col(i) - imperfect.actions.col(i)).norm() > 1e-9;
  EXPECT_GT(differing / demo.size(), 0.9);
}

// The weight diagnostic's origins: asking for them leaves the data bit for bit the same; each
// sample names its behaviour; the imperfect demonstrator deviates from the clean expert more
// than the noisy one; the shares of a weight vector add up by behaviour and by quarter.
TEST(TaskDataset, OriginsNameEachSampleAndLeaveTheDataUnchanged) {
  auto env = pendulum();
  std::string error;
  double mean_deviation[2] = {0.0, 0.0};
  for (int imperfect = 0; imperfect < 2; ++imperfect) {
    const std::string regime = imperfect ? "imperfect_replay" : "replay";
    core::Dataset plain, traced;
    SampleOrigins origins;
    ASSERT_TRUE(make_task_dataset(*env, regime, 2, 8, 1, plain, error)) << error;
    ASSERT_TRUE(make_task_dataset(*env, regime, 2, 8, 1, traced, error, &origins)) << error;
    EXPECT_EQ(plain.observations, traced.observations);
    EXPECT_EQ(plain.actions, traced.actions);
    ASSERT_EQ(origins.behaviour.size(), static_cast<std::size_t>(plain.size()));
    ASSERT_EQ(origins.expert_deviation.size(), static_cast<std::size_t>(plain.size()));
    std::set<std::string> names;
    int demonstrations = 0;
    for (std::int64_t i = 0; i < plain.size(); ++i) {
      const bool demo = plain.sources[i] == core::Source::kDemonstration;
      EXPECT_EQ(origins.behaviour[i] == "demonstration", demo);
      EXPECT_EQ(std::isnan(origins.expert_deviation[i]), !demo);
      names.insert(origins.behaviour[i]);
      if (demo) {
        mean_deviation[imperfect] += origins.expert_deviation[i];
        ++demonstrations;
      }
    }
    mean_deviation[imperfect] /= demonstrations;
    for (const std::string& name : names) {
      EXPECT_TRUE(name == "demonstration" || name == "noisy_expert" || name == "degraded" ||
                  name == "random")
          << name;
    }
    // uniform weights: each behaviour's share is its share of the samples
    const Eigen::VectorXf uniform = Eigen::VectorXf::Ones(plain.size());
    double quarters = 0.0, behaviours = 0.0, demonstration = 0.0;
    for (const auto& [name, share] : weight_shares(uniform, origins)) {
      if (name.rfind("demonstration_q", 0) == 0) {
        quarters += share;
        EXPECT_NEAR(share, 0.25 * demonstrations / plain.size(), 1.0 / plain.size());
      } else {
        behaviours += share;
      }
      if (name == "demonstration")
        demonstration = share;
    }
    EXPECT_NEAR(behaviours, 1.0, 1e-9);
    EXPECT_NEAR(quarters, demonstration, 1e-9);
    EXPECT_NEAR(demonstration, static_cast<double>(demonstrations) / plain.size(), 1e-9);
  }
  EXPECT_GT(mean_deviation[1], 2.0 * mean_deviation[0]);
  // all the weight on the most deviating demonstration sample: the fourth quarter holds it
  core::Dataset data;
  SampleOrigins origins;
  ASSERT_TRUE(make_task_dataset(*env, "imperfect_medium", 1, 2, 1, data, error, &origins));
  std::size_t worst = 0;
  for (std::size_t i = 0; i < origins.expert_deviation.size(); ++i) {
    if (!std::isnan(origins.expert_deviation[i]) &&
        origins.expert_deviation[i] > origins.expert_deviation[worst])
      worst = i;
  }
  Eigen::VectorXf spike = Eigen::VectorXf::Zero(data.size());
  spike(static_cast<Eigen::Index>(worst)) = 5.0f;
  for (const auto& [name, share] : weight_shares(spike, origins)) {
    const bool holds = name == "demonstration" || name == "demonstration_q4";
    EXPECT_DOUBLE_EQ(share, holds ? 1.0 : 0.0) << name;
  }
}

TEST(TaskDataset, UnknownRegimeIsNamed) {
  auto env = pendulum();
  core::Dataset dataset;
  std::string error;
  EXPECT_FALSE(make_task_dataset(*env, "expert_only", 1, 1, 1, dataset, error));
  EXPECT_EQ(error,
            "unknown data regime 'expert_only' (medium, replay, medium_expert, imperfect_medium, "
            "imperfect_replay, imperfect_medium_expert, failing_medium, failing_replay, "
            "failing_medium_expert)");
  EXPECT_FALSE(make_task_dataset(*env, "imperfect_", 1, 1, 1, dataset, error));
}

TEST(Evaluation, BehaviourCloningOfTheNoisyExpertBeatsRandomInClosedLoop) {
  auto env = pendulum();
  core::Dataset dataset;
  std::string error;
  ASSERT_TRUE(make_task_dataset(*env, "medium_expert", 10, 10, 3, dataset, error)) << error;
  core::TrainerConfig config = core::TrainerConfig::quick();
  config.algorithm = core::Algorithm::kBcDemo;
  config.policy_hidden = {128, 128};
  config.policy_steps = 3000;
  const core::TrainingResult result = core::train(dataset, config);
  ASSERT_TRUE(result.ok()) << result.message;
  const sim::EvaluationSummary summary = evaluate_model(*env, result.model, 5, 777);
  ASSERT_EQ(summary.episodes.size(), 5u);
  std::printf("  BC on 10 noisy-expert demos: normalised score %.1f +- %.1f\n", summary.mean_score,
              summary.std_score);
  // uniform random scores 0 by definition; the cloned expert must be far above it
  EXPECT_GT(summary.mean_score, 40.0);
}

TEST(Evaluation, EpisodesCsvHasOneRowPerEpisode) {
  sim::EvaluationSummary summary;
  summary.episodes.resize(2);
  summary.episodes[0].seed = 5;
  summary.episodes[0].episode_return = 1.5;
  summary.episodes[0].normalized_score = 50.0;
  summary.episodes[0].length = 300;
  summary.episodes[0].reason = sim::TerminationReason::kTruncated;
  summary.episodes[1].seed = 6;
  const std::string path = ::testing::TempDir() + "/episodes.csv";
  std::string error;
  ASSERT_TRUE(write_episodes_csv(path, "adr", "pendulum", summary, error)) << error;
  std::ifstream file(path);
  std::stringstream contents;
  contents << file.rdbuf();
  EXPECT_EQ(contents.str(),
            "label,task,episode,seed,return,normalized_score,length,termination,rejected_actions\n"
            "adr,pendulum,0,5,1.5,50,300,truncated,0\n"
            "adr,pendulum,1,6,0,0,0,,0\n");
  EXPECT_FALSE(write_episodes_csv("/no/such/dir/x.csv", "a", "b", summary, error));
  // the temporary beside it cannot be created; the message says where and why
  EXPECT_EQ(error, "cannot create '/no/such/dir/x.csv.tmp." + std::to_string(::getpid()) +
                       "': No such file or directory");
}

}  // namespace
}  // namespace adr_imitation::eval
