// The server's act path (guards, normalise, forward, de-normalise, OOD monitor, clamp, rate
// limit, safe actions, policy adoption, statistics) must not touch the heap once a policy is
// loaded.
#include <gtest/gtest.h>

#include "../common/allocation_counter.h"

#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include "adr_imitation/serve/serving_core.h"
#include "test_models.h"

namespace adr_imitation::serve {
namespace {

long count_allocations_of(const std::function<void()>& body) {
  const long before = testing::allocation_count();
  body();
  return testing::allocation_count() - before;
}

TEST(ServeAllocation, ActPathPerformsNoHeapAllocation) {
  const core::Model model = serve_test::train_tiny_model();
  SafetyConfig config;
  config.max_change = {0.05};
  config.stale_timeout = 0.01;
  config.ood_samples = 16;
  ServingCore core(config);
  LoadResult first = make_served_policy(model, "a", 1, config, {});
  LoadResult second = make_served_policy(model, "b", 2, config, {});
  ASSERT_TRUE(first.ok && second.ok);
  ASSERT_NE(first.policy->ood, nullptr);
  core.slot().publish(std::move(first.policy));

  // the counter itself must see allocations
  ASSERT_GT(count_allocations_of([] { std::vector<int> live(100, 1); }), 0);

  Eigen::VectorXd obs = model.normalizer.state_mean;
  Eigen::VectorXd far = model.normalizer.state_mean + 40.0 * model.normalizer.state_scale;
  // the swap is published outside the counted region; its adoption happens inside
  bool published_second = false;
  const long counted = count_allocations_of([&] {
    double t = 0.0;
    for (int i = 0; i < 2000; ++i) {
      t += 0.001;
      obs(0) = model.normalizer.state_mean(0) + 0.001 * i;
      core.on_observation(obs.data(), obs.size(), t);
      core.evaluate_pending_ood();
      core.on_observation(far.data(), far.size(), t);
      core.evaluate_pending_ood();
      obs(1) = std::numeric_limits<double>::quiet_NaN();
      core.on_observation(obs.data(), obs.size(), t);
      obs(1) = model.normalizer.state_mean(1);
      core.on_observation(obs.data(), obs.size() - 1, t);
      core.on_watchdog(t + 1.0);
      core.store_observation(obs.data(), obs.size(), t);
      core.on_tick(t);
      core.evaluate_pending_ood();
      if (i == 500)
        core.reset_input();
      if (i == 1000 && !published_second) {
        published_second = true;
        const long before = testing::allocation_count();
        core.slot().publish(std::move(second.policy));  // the loader's side, not counted
        testing::set_allocation_count(before);
      }
    }
    const LatencySummary summary = core.compute_time().summary();
    EXPECT_GT(summary.count, 0u);
  });
  EXPECT_EQ(counted, 0);
  EXPECT_EQ(core.counters().policy_swaps, 2u);
  EXPECT_GT(core.counters().ood_evaluations, 0u);
  EXPECT_GT(core.counters().rejected[int(GuardEvent::kWrongLength)], 0u);
}

}  // namespace
}  // namespace adr_imitation::serve
