#include "adr_imitation/serve/serving_core.h"

#include <cmath>

#include "adr_imitation/core/steady_clock.h"

namespace adr_imitation::serve {

using core::steady_seconds;

ServingCore::ServingCore(const SafetyConfig& config) : config_(config) {}

ServingCore::~ServingCore() {
  slot_.retire(policy_);
}

bool ServingCore::adopt_pending() noexcept {
  ServedPolicy* next = slot_.take();
  if (next == nullptr)
    return false;
  if (policy_ != nullptr && policy_->action_dim() == next->action_dim() &&
      policy_->observation_dim() == next->observation_dim()) {
    // the guards continue from what was published (hold-last, rate limit) and the newest input
    next->last_action = policy_->last_action;
    next->newest_observation = policy_->newest_observation;
    next->ood_observation = policy_->ood_observation;
    next->ood_action = policy_->ood_action;
  } else {
    have_last_action_ = false;
    newest_valid_ = false;
    ood_pending_ = false;
  }
  slot_.retire(policy_);
  policy_ = next;
  if (next->settings_update) {
    ++counters_.settings_updates;
    return false;
  }
  ++counters_.policy_swaps;
  return true;
}

void ServingCore::reset_input() noexcept {
  newest_valid_ = false;
  newest_reason_ = GuardEvent::kNone;
  have_observation_ = false;
  ood_pending_ = false;
  ++counters_.input_resets;
}

void ServingCore::begin_step() noexcept {
  result_ = StepResult{};
  result_.swapped = adopt_pending();
}

GuardEvent ServingCore::check(const double* values, std::size_t size) const noexcept {
  if (size != static_cast<std::size_t>(policy_->observation_dim()))
    return GuardEvent::kWrongLength;
  if (!all_finite(values, size))
    return GuardEvent::kNonFiniteObservation;
  return GuardEvent::kNone;
}

bool ServingCore::stale(double now) const noexcept {
  const double timeout = config().stale_timeout;
  return timeout > 0.0 && have_valid_ && now - last_valid_time_ > timeout;
}

const StepResult& ServingCore::on_observation(const double* values, std::size_t size,
                                              double now) noexcept {
  const double start = steady_seconds();
  begin_step();
  ++counters_.observations;
  if (policy_ == nullptr)
    return result_;
  have_observation_ = true;
  const GuardEvent event = check(values, size);
  if (event != GuardEvent::kNone) {
    ++counters_.rejected[static_cast<int>(event)];
    publish_safe(event);
  } else {
    last_valid_time_ = now;
    have_valid_ = true;
    was_stale_ = false;
    act(values, now);
  }
  compute_time_.record(steady_seconds() - start);
  return result_;
}

const StepResult& ServingCore::on_invalid_observation(GuardEvent reason, double now) noexcept {
  if (reason != GuardEvent::kNonFiniteObservation && reason != GuardEvent::kIncompleteObservation)
    reason = GuardEvent::kWrongLength;
  begin_step();
  ++counters_.observations;
  if (policy_ == nullptr)
    return result_;
  have_observation_ = true;
  ++counters_.rejected[static_cast<int>(reason)];
  newest_valid_ = false;
  newest_reason_ = reason;
  publish_safe(reason);
  return result_;
}

GuardEvent ServingCore::store_observation(const double* values, std::size_t size,
                                          double now) noexcept {
  adopt_pending();
  ++counters_.observations;
  if (policy_ == nullptr)
    return GuardEvent::kNone;
  have_observation_ = true;
  const GuardEvent event = check(values, size);
  if (event != GuardEvent::kNone) {
    ++counters_.rejected[static_cast<int>(event)];
    newest_valid_ = false;
    newest_reason_ = event;
    return event;
  }
  policy_->newest_observation = Eigen::Map<const Eigen::VectorXd>(values, size);
  newest_valid_ = true;
  last_valid_time_ = now;
  have_valid_ = true;
  was_stale_ = false;
  return GuardEvent::kNone;
}

void ServingCore::reject_observation(GuardEvent reason) noexcept {
  if (reason != GuardEvent::kNonFiniteObservation && reason != GuardEvent::kIncompleteObservation)
    reason = GuardEvent::kWrongLength;
  adopt_pending();
  ++counters_.observations;
  if (policy_ == nullptr)
    return;
  have_observation_ = true;
  ++counters_.rejected[static_cast<int>(reason)];
  newest_valid_ = false;
  newest_reason_ = reason;
}

const StepResult& ServingCore::on_tick(double now) noexcept {
  const double start = steady_seconds();
  begin_step();
  if (policy_ == nullptr || !have_observation_)
    return result_;
  if (stale(now)) {
    if (!was_stale_) {
      was_stale_ = true;
      ++counters_.stale_periods;
    }
    publish_safe(GuardEvent::kStale);
  } else if (!newest_valid_) {
    publish_safe(newest_reason_);
  } else {
    act(policy_->newest_observation.data(), now);
  }
  compute_time_.record(steady_seconds() - start);
  return result_;
}

const StepResult& ServingCore::on_watchdog(double now) noexcept {
  begin_step();
  if (policy_ == nullptr || !stale(now))
    return result_;
  if (!was_stale_) {
    was_stale_ = true;
    ++counters_.stale_periods;
  }
  publish_safe(GuardEvent::kStale);
  return result_;
}

void ServingCore::act(const double* observation, double now) noexcept {
  ServedPolicy& policy = *policy_;
  const SafetyConfig& settings = policy.config;
  policy.runtime.act(observation, policy.raw_action.data());
  const int dim = policy.action_dim();
  if (!all_finite(policy.raw_action.data(), dim)) {
    publish_safe(GuardEvent::kNonFiniteAction);
    return;
  }
  // The OOD monitor scores the policy's own action in this state. It costs several times the
  // policy, so it runs after the action is published, unless its verdict decides the action.
  if (policy.ood && policy_steps_ % static_cast<std::uint64_t>(settings.ood_every) == 0) {
    if (settings.ood_safe_action) {
      score_ood(observation, policy.raw_action.data());
      result_.ood = ood_result_;
    } else if (settings.ood_max_rate <= 0.0 || !have_ood_time_ ||
               now - last_ood_time_ >= 1.0 / settings.ood_max_rate) {
      have_ood_time_ = true;
      last_ood_time_ = now;
      policy.ood_observation =
          Eigen::Map<const Eigen::VectorXd>(observation, policy.observation_dim());
      policy.ood_action = policy.raw_action;
      ood_pending_ = true;
      result_.ood_pending = true;
    }
  }
  ++policy_steps_;
  result_.out_of_distribution = out_of_distribution_;
  if (out_of_distribution_ && settings.ood_safe_action) {
    publish_safe(GuardEvent::kOutOfDistribution);
    return;
  }
  policy.action = policy.raw_action;
  result_.clamped = clamp_action(policy.limits, policy.action.data());
  if (have_last_action_)
    result_.rate_limited =
        rate_limit_action(policy.limits, policy.last_action.data(), policy.action.data());
  counters_.clamped += result_.clamped;
  counters_.rate_limited += result_.rate_limited;
  finish(true);
}

void ServingCore::score_ood(const double* observation, const double* action) noexcept {
  ServedPolicy& policy = *policy_;
  ood_result_ = policy.ood->evaluate(observation, action, policy.ood_threshold,
                                     policy.config.ood_max_state_support);
  last_ood_log_density_ = ood_result_.log_density;
  last_state_support_ = ood_result_.state_support;
  out_of_distribution_ = ood_result_.out_of_distribution;
  ++counters_.ood_evaluations;
  if (out_of_distribution_)
    ++counters_.ood_steps;
}

const OodEvaluation& ServingCore::evaluate_pending_ood() noexcept {
  if (!ood_pending_ || policy_ == nullptr || !policy_->ood) {
    ood_pending_ = false;
    ood_result_ = OodEvaluation{};
    return ood_result_;
  }
  ood_pending_ = false;
  score_ood(policy_->ood_observation.data(), policy_->ood_action.data());
  return ood_result_;
}

void ServingCore::publish_safe(GuardEvent reason) noexcept {
  ServedPolicy& policy = *policy_;
  switch (policy.config.safe_action) {
    case SafeActionMode::kHoldLast:
      if (have_last_action_)
        policy.action = policy.last_action;
      else
        policy.action.setZero();
      break;
    case SafeActionMode::kZero:
      policy.action.setZero();
      break;
    case SafeActionMode::kFixed:
      policy.action = policy.fixed_action;
      break;
  }
  // the safe action is clamped too, but jumps to its value without the rate limit
  result_.clamped = clamp_action(policy.limits, policy.action.data());
  result_.event = reason;
  finish(false);
}

void ServingCore::finish(bool from_policy) noexcept {
  ServedPolicy& policy = *policy_;
  policy.last_action = policy.action;
  have_last_action_ = true;
  ++counters_.actions[static_cast<int>(from_policy ? GuardEvent::kNone : result_.event)];
  result_.publish = true;
  result_.action = policy.action.data();
  result_.action_dim = policy.action_dim();
}

}  // namespace adr_imitation::serve
