// The policy's single-sample act() must not touch the heap once constructed.
#include <gtest/gtest.h>

#include "../common/allocation_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/core/trainer.h"

namespace adr_imitation::core {
namespace {

TEST(PolicyRuntime, ActPerformsNoHeapAllocation) {
  SyntheticProblemConfig problem_config;
  problem_config.suboptimal_episodes = 5;
  const SyntheticProblem problem = make_synthetic_problem(problem_config);
  TrainerConfig config = TrainerConfig::quick();
  config.algorithm = Algorithm::kBcAll;
  config.policy_hidden = {256, 256};
  config.policy_steps = 10;
  const TrainingResult result = train(problem.dataset, config);
  ASSERT_TRUE(result.ok()) << result.message;
  const PolicyRuntime runtime(result.model);
  Eigen::VectorXd observation = problem.test_states.col(0);
  Eigen::VectorXd action(runtime.action_dim());

  // the counter itself must see allocations: one std::vector proves the hook is live
  const long probe = testing::allocation_count();
  {
    std::vector<int> live(100, 1);
    EXPECT_EQ(live[99], 1);
  }
  ASSERT_GT(testing::allocation_count(), probe);

  const long before = testing::allocation_count();
  for (int i = 0; i < 1000; ++i) {
    observation(0) = 0.001 * i;
    runtime.act(observation, action);
  }
  EXPECT_EQ(testing::allocation_count() - before, 0);
  EXPECT_TRUE(action.allFinite());
}

}  // namespace
}  // namespace adr_imitation::core
