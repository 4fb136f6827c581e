// Built-in tasks: the scripted experts reach >= 95 normalised, uniform random ~0, the degraded
// behaviour lands in the medium band, and every behaviour is deterministic per seed. Test seeds
// 0..9 differ from the seeds the reference returns were measured on (1000..1049).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <set>

#include "adr_imitation/sim/behaviour.h"
#include "adr_imitation/sim/builtin_tasks.h"
#include "adr_imitation/sim/rollout.h"

namespace adr_imitation::sim {
namespace {

std::unique_ptr<Environment> load(const std::string& task) {
  auto loaded = Environment::load(builtin_task_path(task));
  EXPECT_TRUE(loaded.ok()) << loaded.error;
  return std::move(loaded.env);
}

EvaluationSummary run(Environment& env, const std::string& behaviour_name, int episodes) {
  std::string error;
  auto behaviour = make_behaviour(behaviour_name, env, error);
  EXPECT_TRUE(behaviour) << error;
  if (!behaviour)
    return {};
  return evaluate(env, *behaviour, episodes, 0);
}

class BuiltinTask : public ::testing::TestWithParam<std::string> {};

TEST_P(BuiltinTask, HasReferenceReturnsAndAnExpert) {
  auto env = load(GetParam());
  ASSERT_TRUE(env);
  EXPECT_TRUE(env->has_reference_returns());
  std::string error;
  EXPECT_TRUE(make_expert(*env, error)) << error;
}

TEST_P(BuiltinTask, ExpertScoresAtLeast95) {
  auto env = load(GetParam());
  ASSERT_TRUE(env);
  const auto summary = run(*env, "expert", 10);
  ASSERT_EQ(summary.episodes.size(), 10u);
  EXPECT_GE(summary.mean_score, 95.0) << format_summary(summary, GetParam(), "expert");
  for (const auto& episode : summary.episodes) {
    EXPECT_EQ(episode.reason, TerminationReason::kTruncated) << "seed " << episode.seed;
  }
  const auto noisy = run(*env, "noisy_expert", 10);
  EXPECT_GE(noisy.mean_score, 90.0) << format_summary(noisy, GetParam(), "noisy_expert");
}

TEST_P(BuiltinTask, RandomScoresAboutZero) {
  auto env = load(GetParam());
  ASSERT_TRUE(env);
  const auto summary = run(*env, "random", 10);
  EXPECT_NEAR(summary.mean_score, 0.0, 15.0) << format_summary(summary, GetParam(), "random");
}

TEST_P(BuiltinTask, DegradedLandsInTheMediumBand) {
  auto env = load(GetParam());
  ASSERT_TRUE(env);
  const auto summary = run(*env, "degraded", 10);
  EXPECT_GE(summary.mean_score, 25.0) << format_summary(summary, GetParam(), "degraded");
  EXPECT_LE(summary.mean_score, 65.0) << format_summary(summary, GetParam(), "degraded");
}

TEST_P(BuiltinTask, ImperfectExpertLosesTenToThirtyPercent) {
  auto env = load(GetParam());
  ASSERT_TRUE(env);
  const auto summary = run(*env, "imperfect_expert", 10);
  EXPECT_GE(summary.mean_score, 70.0) << format_summary(summary, GetParam(), "imperfect_expert");
  EXPECT_LE(summary.mean_score, 90.0) << format_summary(summary, GetParam(), "imperfect_expert");
}

// The failing demonstrator of the failing_* regimes: mistakes bad enough to fail the task
TEST_P(BuiltinTask, FailingExpertScoresTwentyToFifty) {
  auto env = load(GetParam());
  ASSERT_TRUE(env);
  const auto summary = run(*env, "failing_expert", 10);
  EXPECT_GE(summary.mean_score, 20.0) << format_summary(summary, GetParam(), "failing_expert");
  EXPECT_LE(summary.mean_score, 50.0) << format_summary(summary, GetParam(), "failing_expert");
}

TEST_P(BuiltinTask, SameSeedSameTrajectoryBitForBit) {
  auto env = load(GetParam());
  ASSERT_TRUE(env);
  for (const auto& name : behaviour_names()) {
    std::vector<Eigen::VectorXd> first, second, other;
    std::string error;
    auto behaviour = make_behaviour(name, *env, error);
    ASSERT_TRUE(behaviour) << error;
    auto record = [](std::vector<Eigen::VectorXd>& out) {
      return [&out](const Environment&, const Eigen::VectorXd& observation,
                    const Eigen::VectorXd& action, const StepResult& result) {
        Eigen::VectorXd row(observation.size() + action.size() + 1);
        row << observation, action, result.reward;
        out.push_back(row);
      };
    };
    run_episode(*env, *behaviour, 42, record(first));
    run_episode(*env, *behaviour, 43, record(other));
    run_episode(*env, *behaviour, 42, record(second));
    ASSERT_EQ(first.size(), second.size()) << name;
    for (std::size_t i = 0; i < first.size(); ++i) {
      ASSERT_TRUE((first[i].array() == second[i].array()).all()) << name << " step " << i;
    }
    bool differs = first.size() != other.size();
    for (std::size_t i = 0; !differs && i < first.size(); ++i)
      differs = first[i] != other[i];
    EXPECT_TRUE(differs) << name << ": seeds 42 and 43 gave the same trajectory";
  }
}

// every registered task (sim/builtin_tasks.h): a new task is tested without editing this file
INSTANTIATE_TEST_SUITE_P(Tasks, BuiltinTask, ::testing::ValuesIn(builtin_task_names()));

TEST(SimRollout, PolicyFunctionMatchesBehaviourAndSeedsAreConsecutive) {
  auto env = load("pendulum");
  ASSERT_TRUE(env);
  std::string error;
  auto random = make_behaviour("random", *env, error);
  ASSERT_TRUE(random) << error;
  // a policy function that always pushes: same as a constant behaviour
  const Policy push = [](const Eigen::VectorXd& observation, Eigen::VectorXd& action) {
    ASSERT_EQ(observation.size(), 3);
    ASSERT_EQ(action.size(), 1);
    action[0] = 0.5;
  };
  const auto summary = evaluate(*env, push, 3, 7);
  ASSERT_EQ(summary.episodes.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(summary.episodes[i].seed, 7u + i);
    EXPECT_EQ(summary.episodes[i].length, env->max_episode_steps());
    EXPECT_EQ(summary.episodes[i].behaviour, "policy");
  }
  // by hand: the same episode stepped directly
  env->reset(8);
  Eigen::VectorXd action = Eigen::VectorXd::Constant(1, 0.5);
  while (!env->step(action).done()) {
  }
  EXPECT_DOUBLE_EQ(summary.episodes[1].episode_return, env->episode_return());
  EXPECT_DOUBLE_EQ(summary.episodes[1].normalized_score,
                   env->normalized_score(env->episode_return()));
  const double mean = (summary.episodes[0].episode_return + summary.episodes[1].episode_return +
                       summary.episodes[2].episode_return) /
                      3.0;
  EXPECT_NEAR(summary.mean_return, mean, 1e-9);
  // a NaN-producing policy is survived and counted
  const Policy nan_policy = [](const Eigen::VectorXd&, Eigen::VectorXd& action) {
    action[0] = std::nan("");
  };
  const auto bad = run_episode(*env, nan_policy, 0);
  EXPECT_EQ(bad.rejected_actions, env->max_episode_steps());
  EXPECT_EQ(bad.reason, TerminationReason::kTruncated);
  const std::string table = format_summary(summary, "pendulum", "push");
  EXPECT_NE(table.find("mean return"), std::string::npos);
}

TEST(SimBehaviour, ErrorsAreNamed) {
  auto env = load("pendulum");
  ASSERT_TRUE(env);
  std::string error;
  EXPECT_FALSE(make_behaviour("clever", *env, error));
  EXPECT_EQ(error,
            "unknown behaviour 'clever' (known: expert, noisy_expert, imperfect_expert, "
            "failing_expert, degraded, random, mixture)");
  TaskSpec spec = env->spec();
  spec.expert = "";
  auto no_expert = Environment::create(spec);
  ASSERT_TRUE(no_expert.ok()) << no_expert.error;
  EXPECT_FALSE(make_behaviour("expert", *no_expert.env, error));
  EXPECT_EQ(error, "task 'pendulum' names no scripted expert (key 'expert')");
  EXPECT_TRUE(make_behaviour("random", *no_expert.env, error)) << error;
  spec.expert = "cartpole_swingup";
  auto wrong = Environment::create(spec);
  ASSERT_TRUE(wrong.ok());
  EXPECT_FALSE(make_expert(*wrong.env, error));
  EXPECT_EQ(error, "expert 'cartpole_swingup' needs a joint named 'slider'");
  spec.expert = "magic";
  auto unknown = Environment::create(spec);
  EXPECT_FALSE(make_expert(*unknown.env, error));
  EXPECT_EQ(error,
            "unknown expert 'magic' (known: pendulum_swingup, cartpole_swingup, "
            "reacher_jacobian_pd, mobile_base_navigation)");
}

TEST(SimBehaviour, LqrStabilisesADoubleIntegrator) {
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 1, 0.1, 0, 1;
  B << 0.005, 0.1;
  const Eigen::MatrixXd K =
      dlqr(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1));
  const Eigen::MatrixXd closed = A - B * K;
  EXPECT_LT(closed.eigenvalues().cwiseAbs().maxCoeff(), 1.0);
  // the gain solves the discrete Riccati equation's optimality condition
  EXPECT_GT(K(0, 0), 0.0);
  EXPECT_GT(K(0, 1), 0.0);
}

TEST(SimBehaviour, MixtureDrawsEveryMember) {
  auto env = load("pendulum");
  ASSERT_TRUE(env);
  const auto summary = run(*env, "mixture", 20);
  std::set<std::string> names;
  for (const auto& episode : summary.episodes)
    names.insert(episode.behaviour);
  EXPECT_EQ(names,
            (std::set<std::string>{"mixture/noisy_expert", "mixture/degraded", "mixture/random"}));
}

}  // namespace
}  // namespace adr_imitation::sim
