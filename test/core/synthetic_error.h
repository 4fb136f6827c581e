// The score of the synthetic-problem tests: train, then measure the policy against the known
// expert.
#pragma once

#include <gtest/gtest.h>

#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/core/trainer.h"

namespace adr_imitation::core::testing {

/// Expert-action MSE of the policy trained with `config` on `problem` (1e9 when training
/// fails, which is also a test failure).
inline double policy_error(const SyntheticProblem& problem, const TrainerConfig& config) {
  const TrainingResult result = train(problem.dataset, config);
  EXPECT_TRUE(result.ok()) << result.message;
  if (!result.ok())
    return 1e9;
  const PolicyRuntime runtime(result.model);
  return expert_action_error(problem, [&](const double* s, double* a) { runtime.act(s, a); });
}

}  // namespace adr_imitation::core::testing
