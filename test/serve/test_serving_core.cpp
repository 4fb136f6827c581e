// The ROS-free control path: guards (non-finite / wrong length / stale / clamp / rate limit /
// safe action modes), OOD monitor and calibration, loading failures, and the hot-swap slot.
#include <gtest/gtest.h>

#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <limits>
#include <mutex>
#include <thread>

#include "adr_imitation/core/model_file.h"
#include "adr_imitation/serve/ood_worker.h"
#include "adr_imitation/serve/serving_core.h"
#include "adr_imitation/serve/time_jump.h"
#include "test_models.h"

namespace adr_imitation::serve {
namespace {

const double kNan = std::numeric_limits<double>::quiet_NaN();

// one model for the whole file (training is the slow part)
const core::Model& tiny_model() {
  static const core::Model model = serve_test::train_tiny_model();
  return model;
}

std::unique_ptr<ServedPolicy> make_policy(const SafetyConfig& config,
                                          const core::Model& model = tiny_model()) {
  LoadResult result = make_served_policy(model, "tiny", 0, config, {});
  EXPECT_TRUE(result.ok) << result.message;
  return std::move(result.policy);
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "/serve_core_" + name;
}

Eigen::VectorXd expected_action(const core::Model& model, const Eigen::VectorXd& observation) {
  const core::PolicyRuntime runtime(model);
  Eigen::VectorXd action(runtime.action_dim());
  runtime.act(observation, action);
  return action;
}

TEST(ServingCore, NothingIsPublishedWithoutAPolicy) {
  ServingCore core(SafetyConfig{});
  const double obs[4] = {0, 0, 0, 0};
  EXPECT_FALSE(core.on_observation(obs, 4, 0.0).publish);
  EXPECT_FALSE(core.on_tick(0.1).publish);
  EXPECT_FALSE(core.on_watchdog(10.0).publish);
}

TEST(ServingCore, ActsLikeThePolicyRuntimeWithinLimits) {
  SafetyConfig config;
  config.clamp = false;
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  const Eigen::VectorXd obs = tiny_model().normalizer.state_mean;
  const StepResult& result = core.on_observation(obs.data(), obs.size(), 0.0);
  ASSERT_TRUE(result.publish);
  EXPECT_TRUE(result.swapped);
  EXPECT_EQ(result.event, GuardEvent::kNone);
  const Eigen::VectorXd expected = expected_action(tiny_model(), obs);
  for (int i = 0; i < expected.size(); ++i)
    EXPECT_DOUBLE_EQ(result.action[i], expected(i));
  EXPECT_EQ(core.counters().count(GuardEvent::kNone), 1u);
}

TEST(ServingCore, NonFiniteAndWrongLengthObservationsGiveTheSafeAction) {
  for (SafeActionMode mode :
       {SafeActionMode::kHoldLast, SafeActionMode::kZero, SafeActionMode::kFixed}) {
    SafetyConfig config;
    config.clamp = false;
    config.safe_action = mode;
    config.fixed_action = {0.25, -0.5};
    ServingCore core(config);
    core.slot().publish(make_policy(config));
    Eigen::VectorXd obs = tiny_model().normalizer.state_mean;
    const Eigen::VectorXd good = expected_action(tiny_model(), obs);
    ASSERT_TRUE(core.on_observation(obs.data(), obs.size(), 0.0).publish);
    obs(1) = kNan;
    const StepResult& nan_result = core.on_observation(obs.data(), obs.size(), 0.01);
    ASSERT_TRUE(nan_result.publish);
    EXPECT_EQ(nan_result.event, GuardEvent::kNonFiniteObservation);
    Eigen::VectorXd expected = good;
    if (mode == SafeActionMode::kZero)
      expected.setZero();
    if (mode == SafeActionMode::kFixed)
      expected << 0.25, -0.5;
    for (int i = 0; i < 2; ++i)
      EXPECT_DOUBLE_EQ(nan_result.action[i], expected(i)) << safe_action_mode_name(mode);
    obs(1) = std::numeric_limits<double>::infinity();
    EXPECT_EQ(core.on_observation(obs.data(), obs.size(), 0.02).event,
              GuardEvent::kNonFiniteObservation);
    const StepResult& short_result = core.on_observation(obs.data(), obs.size() - 1, 0.03);
    EXPECT_EQ(short_result.event, GuardEvent::kWrongLength);
    for (int i = 0; i < 2; ++i)
      EXPECT_DOUBLE_EQ(short_result.action[i], expected(i));
    Eigen::VectorXd longer(6);
    longer << obs, 1.0, 2.0;
    longer(1) = 0.0;
    EXPECT_EQ(core.on_observation(longer.data(), longer.size(), 0.03).event,
              GuardEvent::kWrongLength);
    EXPECT_EQ(core.on_observation(nullptr, 0, 0.03).event, GuardEvent::kWrongLength);
    EXPECT_EQ(core.counters().rejected[int(GuardEvent::kWrongLength)], 3u);
    EXPECT_EQ(core.counters().rejected[int(GuardEvent::kNonFiniteObservation)], 2u);
    EXPECT_EQ(core.counters().count(GuardEvent::kWrongLength), 3u);
    EXPECT_EQ(core.counters().count(GuardEvent::kNone), 1u);
  }
}

TEST(ServingCore, StaleInputGivesTheSafeActionUntilFreshInputReturns) {
  SafetyConfig config;
  config.stale_timeout = 0.1;
  config.safe_action = SafeActionMode::kZero;
  config.clamp = false;
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  const Eigen::VectorXd obs = tiny_model().normalizer.state_mean;
  EXPECT_FALSE(core.on_watchdog(5.0).publish);  // no input yet: nothing to answer
  core.on_observation(obs.data(), obs.size(), 10.0);
  EXPECT_FALSE(core.on_watchdog(10.05).publish);
  const StepResult& stale = core.on_watchdog(10.2);
  ASSERT_TRUE(stale.publish);
  EXPECT_EQ(stale.event, GuardEvent::kStale);
  EXPECT_EQ(stale.action[0], 0.0);
  core.on_watchdog(10.3);
  EXPECT_EQ(core.counters().stale_periods, 1u);
  EXPECT_EQ(core.counters().count(GuardEvent::kStale), 2u);
  EXPECT_EQ(core.on_observation(obs.data(), obs.size(), 10.4).event, GuardEvent::kNone);
  EXPECT_FALSE(core.on_watchdog(10.45).publish);
}

TEST(ServingCore, RateModeActsOnTheNewestObservation) {
  SafetyConfig config;
  config.stale_timeout = 0.1;
  config.clamp = false;
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  EXPECT_FALSE(core.on_tick(0.0).publish);
  Eigen::VectorXd obs = tiny_model().normalizer.state_mean;
  EXPECT_EQ(core.store_observation(obs.data(), obs.size(), 1.0), GuardEvent::kNone);
  const Eigen::VectorXd expected = expected_action(tiny_model(), obs);
  for (double t : {1.01, 1.02}) {
    const StepResult& tick = core.on_tick(t);
    ASSERT_TRUE(tick.publish);
    EXPECT_EQ(tick.event, GuardEvent::kNone);
    EXPECT_DOUBLE_EQ(tick.action[1], expected(1));
  }
  obs(0) = kNan;
  EXPECT_EQ(core.store_observation(obs.data(), obs.size(), 1.03),
            GuardEvent::kNonFiniteObservation);
  EXPECT_EQ(core.on_tick(1.04).event, GuardEvent::kNonFiniteObservation);
  EXPECT_EQ(core.on_tick(1.5).event, GuardEvent::kStale);
}

TEST(ServingCore, ClampsToModelLimitsOrOverrides) {
  SafetyConfig config;
  config.clamp = true;
  {
    ServingCore core(config);
    core.slot().publish(make_policy(config));
    const Eigen::VectorXd obs = tiny_model().normalizer.state_mean;
    const StepResult& result = core.on_observation(obs.data(), obs.size(), 0.0);
    for (int i = 0; i < 2; ++i) {
      EXPECT_GE(result.action[i], tiny_model().dataset_summary.action_min(i));
      EXPECT_LE(result.action[i], tiny_model().dataset_summary.action_max(i));
    }
  }
  config.action_min = {-0.01};
  config.action_max = {0.01};
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  Eigen::VectorXd obs = tiny_model().normalizer.state_mean;
  for (int k = 0; k < 20; ++k) {
    obs(0) = k * 0.3 - 3.0;
    const StepResult& result = core.on_observation(obs.data(), obs.size(), 0.0);
    for (int i = 0; i < 2; ++i) {
      EXPECT_GE(result.action[i], -0.01);
      EXPECT_LE(result.action[i], 0.01);
    }
  }
  EXPECT_GT(core.counters().clamped, 0u);
}

TEST(ServingCore, RateLimitBoundsTheChangePerStep) {
  SafetyConfig config;
  config.clamp = false;
  config.max_change = {0.001};
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  Eigen::VectorXd obs = tiny_model().normalizer.state_mean;
  Eigen::VectorXd previous(2);
  core.on_observation(obs.data(), obs.size(), 0.0);
  previous = core.last_action();
  for (int k = 0; k < 20; ++k) {
    obs = tiny_model().normalizer.state_mean +
          tiny_model().normalizer.state_scale * ((k % 2) ? 2.0 : -2.0);
    const StepResult& result = core.on_observation(obs.data(), obs.size(), 0.0);
    for (int i = 0; i < 2; ++i)
      EXPECT_LE(std::abs(result.action[i] - previous(i)), 0.001 + 1e-12);
    previous = core.last_action();
  }
  EXPECT_GT(core.counters().rate_limited, 0u);
}

TEST(ServingCore, LimitOverridesOfTheWrongLengthAreRejectedAtLoad) {
  SafetyConfig config;
  config.action_min = {0, 0, 0};
  const LoadResult result = make_served_policy(tiny_model(), "tiny", 0, config, {});
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("action_min has 3 values"), std::string::npos) << result.message;
  config = SafetyConfig{};
  config.safe_action = SafeActionMode::kFixed;
  config.fixed_action = {1.0};
  EXPECT_FALSE(make_served_policy(tiny_model(), "tiny", 0, config, {}).ok);
}

TEST(OodMonitor, StateSupportTestFlagsFarStatesIndependentlyOfTheDensity) {
  const core::Model& model = tiny_model();
  const Eigen::VectorXd near = model.normalizer.state_mean;
  const Eigen::VectorXd far = model.normalizer.state_mean + 50.0 * model.normalizer.state_scale;
  const auto flagged = [&](double threshold, double max_support, const Eigen::VectorXd& state) {
    SafetyConfig config;
    config.ood_threshold = threshold;
    config.ood_max_state_support = max_support;
    config.ood_max_rate = 0.0;
    ServingCore core(config);
    core.slot().publish(make_policy(config));
    EXPECT_TRUE(core.on_observation(state.data(), state.size(), 0.0).ood_pending);
    return core.evaluate_pending_ood().out_of_distribution;
  };
  // a threshold no density reaches down to: only the support test can flag
  EXPECT_TRUE(flagged(-1e9, 3.0, far));
  EXPECT_FALSE(flagged(-1e9, 3.0, near));
  EXPECT_FALSE(flagged(-1e9, 0.0, far));  // 0 disables it
  // a threshold every density is below: flagged wherever the state is
  EXPECT_TRUE(flagged(1e9, 0.0, near));
  SafetyConfig bad;
  bad.ood_max_state_support = -1.0;
  EXPECT_EQ(bad.check(), "ood_max_state_support must be finite and >= 0");
}

TEST(OodMonitor, CalibratedThresholdSeparatesFarStates) {
  const core::Model& model = tiny_model();
  double threshold = 0.0;
  ASSERT_TRUE(calibrated_threshold(model, 1.0, &threshold));
  EXPECT_LT(threshold, model.metric(kDemoQuantile1, 0.0));
  SafetyConfig config;
  config.ood_max_rate = 0.0;  // every action scored
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  ASSERT_NE(core.slot().published(), 0u);
  // training-like states: in distribution
  const core::SyntheticProblem problem = [] {
    core::SyntheticProblemConfig c;
    c.state_dim = 4;
    c.action_dim = 2;
    c.test_states = 10;
    c.suboptimal_episodes = 20;
    c.demonstration_episodes = 4;
    c.seed = 1;
    return core::make_synthetic_problem(c);
  }();
  // the demonstrations' states (where P* was fitted): at most a few percent flagged
  int ood_near = 0, near = 0;
  for (std::int64_t i : problem.dataset.indices_of(core::Source::kDemonstration)) {
    const Eigen::VectorXd obs = problem.dataset.observations.col(i);
    ASSERT_TRUE(core.on_observation(obs.data(), obs.size(), 0.0).ood_pending);
    const OodEvaluation& ood = core.evaluate_pending_ood();
    ASSERT_TRUE(ood.evaluated);
    ood_near += ood.out_of_distribution;
    ++near;
  }
  EXPECT_LE(ood_near, near / 20) << ood_near << " of " << near;
  // far states: out of distribution, low support
  const Eigen::VectorXd far = model.normalizer.state_mean + 50.0 * model.normalizer.state_scale;
  core.on_observation(far.data(), far.size(), 0.0);
  const OodEvaluation result = core.evaluate_pending_ood();
  EXPECT_TRUE(result.out_of_distribution) << result.log_density << " vs " << threshold;
  EXPECT_TRUE(result.outside_support);
  EXPECT_GT(result.state_support, 10.0);
  // deterministic: fixed noise
  core.on_observation(far.data(), far.size(), 0.0);
  EXPECT_EQ(core.evaluate_pending_ood().log_density, result.log_density);
  // nothing due twice
  EXPECT_FALSE(core.evaluate_pending_ood().evaluated);
}

TEST(OodMonitor, ScoreComesAfterTheActionUnlessItDecidesTheAction) {
  const core::Model& model = tiny_model();
  const Eigen::VectorXd state = model.normalizer.state_mean + 0.2 * model.normalizer.state_scale;
  // default: the action is computed without the monitor; its score is due afterwards, for the
  // very observation and action of that step even after later steps without a score
  SafetyConfig config;
  config.ood_every = 2;
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  const StepResult& first = core.on_observation(state.data(), state.size(), 0.0);
  EXPECT_TRUE(first.publish);
  EXPECT_FALSE(first.ood.evaluated);
  EXPECT_TRUE(first.ood_pending);
  EXPECT_EQ(core.counters().ood_evaluations, 0u);
  const Eigen::VectorXd action = Eigen::Map<const Eigen::VectorXd>(first.action, 2);
  const Eigen::VectorXd other = model.normalizer.state_mean - model.normalizer.state_scale;
  EXPECT_FALSE(core.on_observation(other.data(), other.size(), 0.0).ood_pending);  // every 2nd
  const OodEvaluation deferred = core.evaluate_pending_ood();
  ASSERT_TRUE(deferred.evaluated);
  EXPECT_EQ(core.counters().ood_evaluations, 1u);
  OodMonitor monitor(model, config.ood_samples, config.ood_seed);
  EXPECT_EQ(deferred.log_density, monitor.log_density(state.data(), action.data()));
  // with ood_safe_action the verdict is needed first: scored inside the step
  config.ood_safe_action = true;
  ServingCore guarded(config);
  guarded.slot().publish(make_policy(config));
  const StepResult& inline_result = guarded.on_observation(state.data(), state.size(), 0.0);
  EXPECT_TRUE(inline_result.ood.evaluated);
  EXPECT_FALSE(inline_result.ood_pending);
  EXPECT_EQ(inline_result.ood.log_density, deferred.log_density);
}

TEST(TimeJumpDetector, BackwardStepsAlwaysForwardStepsBeyondTheThreshold) {
  TimeJumpDetector detector(5.0);
  EXPECT_EQ(detector.update(0.0, 0.0), TimeJump::kNone);  // sim time without a clock yet
  EXPECT_EQ(detector.update(100.0, 1.0), TimeJump::kNone);
  EXPECT_EQ(detector.update(100.05, 1.05), TimeJump::kNone);
  EXPECT_EQ(detector.update(100.05, 1.5), TimeJump::kNone);  // a clock standing still (pause)
  // a simulator restart: the clock starts again near zero
  EXPECT_EQ(detector.update(0.02, 1.6), TimeJump::kBackward);
  EXPECT_EQ(detector.last_jump_from(), 100.05);
  EXPECT_EQ(detector.last_jump_to(), 0.02);
  EXPECT_EQ(detector.update(0.04, 1.62), TimeJump::kNone);
  // forward: a step beyond the elapsed monotonic time plus the threshold
  EXPECT_EQ(detector.update(4.0, 1.63), TimeJump::kNone);       // 3.96 s ahead: below 5
  EXPECT_EQ(detector.update(24.0, 16.63), TimeJump::kNone);     // 20 s in 15 s of wall time
  EXPECT_EQ(detector.update(40.0, 16.64), TimeJump::kForward);  // 16 s in 10 ms
  EXPECT_EQ(detector.backward_jumps(), 1u);
  EXPECT_EQ(detector.forward_jumps(), 1u);
  // a timer's check never reports forward progress, however fast the clock runs
  EXPECT_EQ(detector.update(500.0, 16.65, false), TimeJump::kNone);
  EXPECT_EQ(detector.update(499.0, 16.66, false), TimeJump::kBackward);
  TimeJumpDetector backward_only(0.0);
  backward_only.update(1.0, 0.0);
  EXPECT_EQ(backward_only.update(1000.0, 0.001), TimeJump::kNone);
  EXPECT_EQ(backward_only.update(999.0, 0.002), TimeJump::kBackward);
}

// A lockstep simulator runs sim time about 575 times faster than wall time: a 20 Hz wall timer
// sees about 29 s of sim time between its checks, observations see one control period.
TEST(TimeJumpDetector, NormalProgressIsNeverAJumpAtAnyRealTimeFactor) {
  for (const double real_time_factor : {1.0, 10.0, 575.0, 1e5}) {
    TimeJumpDetector detector(10.0);
    const double period = 0.05;  // sim seconds per observation
    double sim = 1.0, wall = 0.0, next_timer = 0.0;
    for (int step = 0; step < 20000; ++step) {
      sim += period;
      wall += period / real_time_factor;
      ASSERT_EQ(detector.update(sim, wall, true), TimeJump::kNone) << real_time_factor;
      if (wall >= next_timer) {
        ASSERT_EQ(detector.update(sim, wall, false), TimeJump::kNone) << real_time_factor;
        next_timer = wall + 0.05;
      }
    }
    EXPECT_EQ(detector.forward_jumps(), 0u);
    // a skipped bag section between two observations is still a jump
    EXPECT_EQ(detector.update(sim + 60.0, wall + 0.001, true), TimeJump::kForward);
  }
}

TEST(OodWorker, ScoresOnItsOwnThreadLikeTheInlineMonitorAndTheNewestStepWins) {
  const core::Model& model = tiny_model();
  SafetyConfig config;
  config.ood_max_rate = 0.0;
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  std::mutex mutex;
  std::vector<OodWorker::Score> scores;
  std::vector<std::thread::id> threads;
  std::condition_variable scored;
  OodWorker worker([&](const OodWorker::Score& score) {
    std::lock_guard<std::mutex> lock(mutex);
    scores.push_back(score);
    threads.push_back(std::this_thread::get_id());
    scored.notify_all();
  });
  const Eigen::VectorXd near = model.normalizer.state_mean;
  const Eigen::VectorXd far = model.normalizer.state_mean + 50.0 * model.normalizer.state_scale;
  // the inline verdicts of the same steps
  const auto inline_score = [&](const Eigen::VectorXd& state) {
    ServingCore reference(config);
    reference.slot().publish(make_policy(config));
    reference.on_observation(state.data(), state.size(), 0.0);
    return reference.evaluate_pending_ood();
  };
  const OodEvaluation near_expected = inline_score(near), far_expected = inline_score(far);
  // submit never blocks the control path: while the worker holds its lock for a moment (on
  // starting, or after a score) the step is skipped and counted as dropped, so try again
  std::size_t skipped = 0;
  for (const auto& [state, stamp] : {std::pair{near, 1.0}, std::pair{far, 2.0}}) {
    const StepResult& result = core.on_observation(state.data(), state.size(), 0.0);
    ASSERT_TRUE(result.ood_pending);
    const ServedPolicy& policy = *core.policy();
    while (!worker.submit(policy, policy.ood_observation.data(), policy.ood_action.data(), stamp)) {
      ASSERT_LT(++skipped, 1000000u);
      std::this_thread::yield();
    }
    std::unique_lock<std::mutex> lock(mutex);
    ASSERT_TRUE(scored.wait_for(lock, std::chrono::seconds(10),
                                [&] { return scores.size() == (stamp == 1.0 ? 1u : 2u); }));
  }
  EXPECT_EQ(scores[0].stamp, 1.0);
  EXPECT_EQ(scores[0].ood.log_density, near_expected.log_density);
  EXPECT_FALSE(scores[0].ood.out_of_distribution);
  EXPECT_EQ(scores[1].ood.log_density, far_expected.log_density);
  EXPECT_TRUE(scores[1].ood.out_of_distribution);
  EXPECT_TRUE(scores[1].ood.outside_support);
  EXPECT_NE(threads[0], std::this_thread::get_id());
  EXPECT_EQ(worker.evaluations(), 2u);
  EXPECT_EQ(worker.flagged(), 1u);
  EXPECT_TRUE(worker.out_of_distribution());
  // a burst faster than the monitor: some steps are dropped, the newest one is always scored
  for (int i = 0; i < 200; ++i) {
    const StepResult& result = core.on_observation(near.data(), near.size(), 0.0);
    const ServedPolicy& policy = *core.policy();
    if (result.ood_pending)
      worker.submit(policy, policy.ood_observation.data(), policy.ood_action.data(), 10.0 + i);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (worker.evaluations() + worker.dropped() < 202u + skipped &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(worker.evaluations() + worker.dropped(), 202u + skipped);
  {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(scores.size(), worker.evaluations());
    for (std::size_t i = 1; i < scores.size(); ++i)
      EXPECT_GT(scores[i].stamp, scores[i - 1].stamp);  // in order, never an older step again
  }
  // a model without density models: nothing to score
  const core::Model bc = serve_test::train_tiny_model(4, 2, 3, false);
  std::unique_ptr<ServedPolicy> plain = make_policy(config, bc);
  EXPECT_FALSE(worker.submit(*plain, near.data(), near.data(), 0.0));
}

TEST(OodMonitor, DeferredScoresAreLimitedToTheirRateInlineOnesAreNot) {
  const core::Model& model = tiny_model();
  const Eigen::VectorXd state = model.normalizer.state_mean;
  SafetyConfig config;
  config.ood_max_rate = 10.0;  // one score per 0.1 s
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  std::vector<double> scored_at;
  for (int k = 0; k <= 25; ++k) {
    const double now = 0.01 * k;
    if (core.on_observation(state.data(), state.size(), now).ood_pending)
      scored_at.push_back(now);
  }
  ASSERT_EQ(scored_at.size(), 3u);
  EXPECT_DOUBLE_EQ(scored_at[1], 0.1);
  EXPECT_DOUBLE_EQ(scored_at[2], 0.2);
  config.ood_safe_action = true;  // the verdict decides the action: every step
  ServingCore guarded(config);
  guarded.slot().publish(make_policy(config));
  for (int k = 0; k < 5; ++k)
    EXPECT_TRUE(guarded.on_observation(state.data(), state.size(), 0.001 * k).ood.evaluated);
  config.ood_max_rate = -1.0;
  EXPECT_EQ(config.check(), "ood_max_rate must be finite and >= 0 (0 = no limit)");
}

TEST(ServingCore, InputResetForgetsTheOldTimelineButKeepsTheLastAction) {
  const core::Model& model = tiny_model();
  SafetyConfig config;
  config.clamp = false;
  config.ood_enabled = false;
  config.stale_timeout = 0.0;
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  const Eigen::VectorXd state = model.normalizer.state_mean;
  ASSERT_EQ(core.store_observation(state.data(), state.size(), 0.0), GuardEvent::kNone);
  ASSERT_TRUE(core.on_tick(0.01).publish);
  const Eigen::VectorXd last = core.last_action();
  core.reset_input();
  // fixed-rate mode: the stored observation belongs to the old timeline; nothing is acted on
  EXPECT_FALSE(core.on_tick(0.02).publish);
  EXPECT_EQ(core.counters().input_resets, 1u);
  EXPECT_EQ(core.last_action(), last);
  ASSERT_EQ(core.store_observation(state.data(), state.size(), 0.03), GuardEvent::kNone);
  const StepResult& again = core.on_tick(0.04);
  EXPECT_TRUE(again.publish);
  EXPECT_EQ(again.event, GuardEvent::kNone);
}

TEST(SafetyConfig, TheSmallerOfTheCommonAndThePerDimensionRateLimitApplies) {
  SafetyConfig config;
  config.max_action_change = 0.2;
  config.max_change = {0.5, 0.1};
  ActionLimits limits;
  ASSERT_EQ(resolve_limits(tiny_model(), config, &limits), "");
  EXPECT_EQ(limits.max_change(0), 0.2);
  EXPECT_EQ(limits.max_change(1), 0.1);
  config.max_change = {0.0, 0.05};
  ASSERT_EQ(resolve_limits(tiny_model(), config, &limits), "");
  EXPECT_EQ(limits.max_change(0), 0.2);  // 0 = off: the common limit alone
  config.max_action_change = -0.1;
  EXPECT_EQ(config.check(), "max_action_change must be finite and >= 0 (0 disables)");
  config.max_action_change = 0.0;
  config.stale_timeout = -1.0;
  EXPECT_EQ(config.check(),
            "stale_timeout must be a finite number of seconds >= 0 (0 disables the watchdog)");
}

TEST(ServingCore, SettingsUpdateAppliesNewLimitsWithoutCountingASwap) {
  const core::Model& model = tiny_model();
  SafetyConfig config;
  config.clamp = false;
  config.ood_enabled = false;
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  const Eigen::VectorXd state = model.normalizer.state_mean + model.normalizer.state_scale;
  const StepResult& free_result = core.on_observation(state.data(), state.size(), 0.0);
  ASSERT_TRUE(free_result.swapped);
  const double raw = free_result.action[0];
  SafetyConfig tight = config;
  tight.clamp = true;
  tight.action_min = {-std::abs(raw) / 4};
  tight.action_max = {std::abs(raw) / 4};
  tight.stale_timeout = 2.0;
  LoadResult rebuilt = make_served_policy(model, "tiny", 0, tight, {});
  ASSERT_TRUE(rebuilt.ok) << rebuilt.message;
  rebuilt.policy->settings_update = true;
  core.slot().publish(std::move(rebuilt.policy));
  const StepResult& limited = core.on_observation(state.data(), state.size(), 0.1);
  EXPECT_FALSE(limited.swapped);
  EXPECT_TRUE(limited.clamped);
  EXPECT_DOUBLE_EQ(std::abs(limited.action[0]), std::abs(raw) / 4);
  EXPECT_EQ(core.config().stale_timeout, 2.0);
  EXPECT_EQ(core.counters().policy_swaps, 1u);
  EXPECT_EQ(core.counters().settings_updates, 1u);
}

TEST(OodMonitor, SafeActionWhileOutOfDistributionWhenConfigured) {
  SafetyConfig config;
  config.ood_safe_action = true;
  config.safe_action = SafeActionMode::kFixed;
  config.fixed_action = {0.0, 0.0};
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  const core::Model& model = tiny_model();
  const Eigen::VectorXd far = model.normalizer.state_mean - 50.0 * model.normalizer.state_scale;
  const StepResult& result = core.on_observation(far.data(), far.size(), 0.0);
  EXPECT_EQ(result.event, GuardEvent::kOutOfDistribution);
  EXPECT_EQ(result.action[0], 0.0);
  EXPECT_EQ(core.counters().count(GuardEvent::kOutOfDistribution), 1u);
}

TEST(OodMonitor, ModelsWithoutDensityModelsHaveNoMonitor) {
  const core::Model bc = serve_test::train_tiny_model(4, 2, 3, false);
  SafetyConfig config;
  ServingCore core(config);
  core.slot().publish(make_policy(config, bc));
  const Eigen::VectorXd obs = bc.normalizer.state_mean;
  const StepResult& result = core.on_observation(obs.data(), obs.size(), 0.0);
  EXPECT_TRUE(result.publish);
  EXPECT_FALSE(result.ood_pending);
  EXPECT_FALSE(core.evaluate_pending_ood().evaluated);
  EXPECT_EQ(core.policy()->ood, nullptr);
}

TEST(LoadServedPolicy, BadFilesAndOtherDimensionsAreRejectedWithAMessage) {
  const std::string good = temp_path("good.adrmodel");
  ASSERT_TRUE(core::save_model(good, tiny_model()).ok);
  LoadResult result = load_served_policy(good, SafetyConfig{}, {4, 2, {}});
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_NE(result.policy->checksum, 0u);
  EXPECT_NE(result.message.find("4 -> 2"), std::string::npos) << result.message;

  result = load_served_policy(temp_path("missing"), SafetyConfig{}, {});
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("cannot open"), std::string::npos);

  // truncated copy
  std::string bytes = core::serialize_model(tiny_model());
  const std::string truncated = temp_path("truncated.adrmodel");
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  result = load_served_policy(truncated, SafetyConfig{}, {});
  EXPECT_FALSE(result.ok);
  EXPECT_FALSE(result.message.empty());

  // other dimensions
  result = load_served_policy(good, SafetyConfig{}, {5, 2, {}});
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("dimensions"), std::string::npos) << result.message;

  // data spec check
  LoadExpectation expectation;
  expectation.check_data_spec = [](const core::Model&) { return std::string("topic differs"); };
  result = load_served_policy(good, SafetyConfig{}, expectation);
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.message.find("topic differs"), std::string::npos);
}

TEST(PolicySlot, SwapKeepsGuardStateAndFreesOldPoliciesOffTheControlPath) {
  SafetyConfig config;
  config.clamp = false;
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  const Eigen::VectorXd obs = tiny_model().normalizer.state_mean;
  core.on_observation(obs.data(), obs.size(), 0.0);
  const ServedPolicy* first = core.policy();
  const core::Model other = serve_test::train_tiny_model(4, 2, 7);
  // two publications before the control path looks: the second wins
  core.slot().publish(make_policy(config));
  core.slot().publish(make_policy(config, other));
  const StepResult& result = core.on_observation(obs.data(), obs.size(), 0.0);
  EXPECT_TRUE(result.swapped);
  EXPECT_NE(core.policy(), first);
  const Eigen::VectorXd expected = expected_action(other, obs);
  EXPECT_DOUBLE_EQ(result.action[0], expected(0));
  EXPECT_EQ(core.counters().policy_swaps, 2u);
}

TEST(PolicySlot, ConcurrentPublishWhileActing) {
  SafetyConfig config;
  ServingCore core(config);
  core.slot().publish(make_policy(config));
  std::vector<std::unique_ptr<ServedPolicy>> ready;
  for (int i = 0; i < 20; ++i)
    ready.push_back(make_policy(config));
  std::thread loader([&] {
    for (auto& policy : ready) {
      core.slot().publish(std::move(policy));
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  const Eigen::VectorXd obs = tiny_model().normalizer.state_mean;
  int published = 0;
  for (int i = 0; i < 20000; ++i)
    published += core.on_observation(obs.data(), obs.size(), 0.0).publish;
  loader.join();
  EXPECT_EQ(published, 20000);
  EXPECT_GE(core.counters().policy_swaps, 2u);
}

TEST(Statistics, PercentilesOfTheWindow) {
  LatencyStatistics stats(100);
  for (int i = 1; i <= 200; ++i)
    stats.record(i * 1e-6);
  const LatencySummary summary = stats.summary();
  EXPECT_EQ(summary.count, 200u);
  EXPECT_NEAR(summary.p50, 150e-6, 1.5e-6);
  EXPECT_NEAR(summary.p99, 199e-6, 1.5e-6);
  EXPECT_DOUBLE_EQ(summary.max, 200e-6);
  RateMeter meter;
  meter.rate(0.0);
  for (int i = 0; i < 50; ++i)
    meter.tick();
  EXPECT_DOUBLE_EQ(meter.rate(0.5), 100.0);
}

TEST(SafetyConfig, ChecksNameTheParameter) {
  SafetyConfig config;
  config.safe_action = SafeActionMode::kFixed;
  EXPECT_NE(config.check().find("safe_action_values"), std::string::npos);
  config = SafetyConfig{};
  config.max_change = {-1.0};
  EXPECT_NE(config.check().find("max_action_change"), std::string::npos);
  config = SafetyConfig{};
  config.ood_samples = 0;
  EXPECT_NE(config.check().find("ood_samples"), std::string::npos);
  EXPECT_TRUE(SafetyConfig{}.check().empty());
  SafeActionMode mode;
  EXPECT_TRUE(parse_safe_action_mode("hold_last", &mode));
  EXPECT_FALSE(parse_safe_action_mode("brake", &mode));
}

}  // namespace
}  // namespace adr_imitation::serve
