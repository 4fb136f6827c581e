// Safety guards of the policy server (ROS-free): what is published instead of the policy's
// action, action limits, the rate limit, and the counters of every guard event.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "adr_imitation/core/model.h"

namespace adr_imitation::serve {

/// What is published when no action may be computed (bad input, stale input, OOD).
enum class SafeActionMode : std::uint8_t {
  kHoldLast,  ///< the last published action (zeros before the first one)
  kZero,      ///< all zeros
  kFixed,     ///< a configured vector
};

/// "hold_last", "zero", "fixed".
const char* safe_action_mode_name(SafeActionMode mode);
/// Parses a name of safe_action_mode_name(); false when unknown.
bool parse_safe_action_mode(const std::string& name, SafeActionMode* mode);

/// Why the published action is not the policy's own (kNone: it is).
enum class GuardEvent : std::uint8_t {
  kNone = 0,
  kNonFiniteObservation,   ///< a NaN/Inf value in the observation
  kWrongLength,            ///< the observation has the wrong number of values
  kStale,                  ///< no valid observation within the stale timeout
  kNonFiniteAction,        ///< the policy produced NaN/Inf (never expected; guarded anyway)
  kOutOfDistribution,      ///< OOD monitor above threshold with ood_safe_action on
  kIncompleteObservation,  ///< a data-spec source has no message within max_slop
  kCount
};

/// "none", "non_finite_observation", "wrong_length", "stale", "non_finite_action",
/// "out_of_distribution", "incomplete_observation".
const char* guard_event_name(GuardEvent event);

/// Counts since start (or the last reset).
struct GuardCounters {
  /// Safe actions published per reason (index = GuardEvent; kNone counts policy actions).
  std::array<std::uint64_t, static_cast<int>(GuardEvent::kCount)> actions{};
  std::uint64_t observations = 0;  ///< observations received (valid or not)
  /// Observations rejected per reason (kNonFiniteObservation, kWrongLength,
  /// kIncompleteObservation).
  std::array<std::uint64_t, static_cast<int>(GuardEvent::kCount)> rejected{};
  std::uint64_t clamped = 0;           ///< actions with at least one value clamped
  std::uint64_t rate_limited = 0;      ///< actions with at least one value rate limited
  std::uint64_t stale_periods = 0;     ///< times the input went stale
  std::uint64_t ood_steps = 0;         ///< OOD evaluations below the threshold
  std::uint64_t ood_evaluations = 0;   ///< OOD evaluations
  std::uint64_t policy_swaps = 0;      ///< models adopted by the control path
  std::uint64_t settings_updates = 0;  ///< reconfigurations adopted (same model, new settings)
  std::uint64_t input_resets = 0;      ///< reset_input() calls (time jumps)

  std::uint64_t count(GuardEvent event) const { return actions[static_cast<int>(event)]; }
};

/// Configuration of the guards and of the OOD monitor (the node reads it from parameters).
struct SafetyConfig {
  /// Seconds without a valid observation after which the safe action is published (0: off;
  /// negative is refused).
  double stale_timeout = 0.5;
  SafeActionMode safe_action = SafeActionMode::kHoldLast;
  /// kFixed: the safe action (action_dim values).
  std::vector<double> fixed_action;
  /// Clamp every published action to [lower, upper].
  bool clamp = true;
  /// Overrides of the model's limits (empty: the model's; else action_dim values, or one value
  /// for every dimension).
  std::vector<double> action_min, action_max;
  /// Maximum change of every value per published action (0: off).
  double max_action_change = 0.0;
  /// Per-dimension maximum change (empty or 0: off; one value or action_dim values). Where both
  /// limits are on, the smaller one applies.
  std::vector<double> max_change;

  /// Out-of-distribution monitor (needs a model with density models).
  bool ood_enabled = true;
  /// log P*(pi(s)|s) below this is out of distribution; NaN: calibrated from the model.
  double ood_threshold = std::numeric_limits<double>::quiet_NaN();
  /// Calibration: threshold = q1 - ood_margin * (q50 - q1) of the demonstrations' densities.
  double ood_margin = 1.0;
  /// A state further than this many standard deviations outside the training data's
  /// observation range is out of distribution whatever the density says (the VAE's density
  /// extrapolates far from its data); 0 disables this test.
  double ood_max_state_support = 3.0;
  int ood_samples = 16;  ///< importance samples per evaluation
  int ood_every = 1;     ///< evaluate on every N-th policy action
  /// At most this many scores per second (monotonic clock) after the action; 0 = every N-th
  /// action. Scores that decide the action (ood_safe_action) are never rate limited.
  double ood_max_rate = 100.0;
  /// Publish the safe action while out of distribution. The OOD score is then computed before
  /// each action (on the critical path); otherwise after the action is published.
  bool ood_safe_action = false;
  std::uint64_t ood_seed = 0;  ///< seed of the fixed estimator noise

  /// Empty when usable; otherwise what is wrong (names the parameter).
  std::string check() const;
};

/// Limits in effect for one model: clamp range and per-step change (inf / 0 when off).
struct ActionLimits {
  Eigen::VectorXd lower, upper, max_change;
};

/// The model's limits (the action range of its training data) with the config's overrides
/// applied. Returns an empty string, or why the overrides do not fit the model.
std::string resolve_limits(const core::Model& model, const SafetyConfig& config,
                           ActionLimits* limits);

/// Clamps `action` to the limits in place; true when any value changed.
bool clamp_action(const ActionLimits& limits, double* action) noexcept;

/// Limits the change of `action` relative to `previous` in place; true when any value changed.
bool rate_limit_action(const ActionLimits& limits, const double* previous, double* action) noexcept;

/// True when all `size` values are finite.
bool all_finite(const double* values, std::size_t size) noexcept;

}  // namespace adr_imitation::serve
