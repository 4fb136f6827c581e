// The control path of the policy server without ROS: observation guards, policy inference,
// limits, rate limit, OOD monitor, stale-input watchdog and the hot-swap point. One thread (the
// control thread) calls everything below except slot().publish(), which loaders call.
//
//   ServingCore core(config);
//   core.slot().publish(std::move(load_served_policy(path, config, {}).policy));  // loader
//   const StepResult& r = core.on_observation(values, size, now);                 // control
//   if (r.publish) send(r.action, r.action_dim);
//   if (r.ood_pending) report(core.evaluate_pending_ood());   // after the action is out
// Nothing on the control path allocates or throws once a policy has been adopted, and nothing
// on it starts a thread: the OOD score is computed after the action (evaluate_pending_ood())
// unless the configuration asks for OOD-triggered safe actions, which need it first.
#pragma once

#include <cstddef>
#include <memory>

#include <Eigen/Core>

#include "adr_imitation/serve/policy_slot.h"
#include "adr_imitation/serve/safety.h"
#include "adr_imitation/serve/statistics.h"

namespace adr_imitation::serve {

/// The outcome of one control step.
struct StepResult {
  bool publish = false;  ///< false: nothing to send (no policy yet, or no input yet)
  GuardEvent event = GuardEvent::kNone;  ///< why a safe action was sent (kNone: the policy's)
  bool clamped = false;
  bool rate_limited = false;
  /// The OOD monitor ran inside this step (only with ood_safe_action, which needs its verdict
  /// before the action); `ood` holds it.
  OodEvaluation ood;
  /// The OOD score of this step's action is due: call evaluate_pending_ood() after publishing.
  bool ood_pending = false;
  bool out_of_distribution = false;  ///< the newest verdict of the OOD monitor
  bool swapped = false;              ///< a new model was adopted at this step
  const double* action = nullptr;
  int action_dim = 0;
};

class ServingCore {
 public:
  /// `config` must pass config.check().
  explicit ServingCore(const SafetyConfig& config);
  ~ServingCore();
  ServingCore(const ServingCore&) = delete;
  ServingCore& operator=(const ServingCore&) = delete;

  /// The settings in force: the adopted policy's (a reconfiguration arrives as a policy built
  /// from the same model with new settings), or the constructor's before the first policy.
  const SafetyConfig& config() const { return policy_ != nullptr ? policy_->config : config_; }
  /// Where loaders publish new policies (thread-safe).
  PolicySlot& slot() { return slot_; }

  // --- control thread only ---

  /// Adopts a pending policy if one was published; true when it is another model (false for a
  /// reconfiguration of the running one, counted in counters().settings_updates). Every on_*
  /// call does this first.
  bool adopt_pending() noexcept;
  /// The policy in use (null before the first one).
  const ServedPolicy* policy() const { return policy_; }

  /// Mode "every observation": `size` values arrived at `now` (seconds, monotonic). Validates
  /// them, acts (or substitutes the safe action) and returns what to publish.
  const StepResult& on_observation(const double* values, std::size_t size, double now) noexcept;

  /// An observation the source could not compose (`reason` is kNonFiniteObservation,
  /// kWrongLength or kIncompleteObservation): counted; the safe action is its answer.
  const StepResult& on_invalid_observation(GuardEvent reason, double now) noexcept;

  /// Mode "fixed rate": stores a valid observation (or marks the input invalid) without acting.
  /// Returns the guard event of the check (kNone when stored).
  GuardEvent store_observation(const double* values, std::size_t size, double now) noexcept;
  /// Mode "fixed rate": an observation the source could not compose; the next ticks publish the
  /// safe action until a valid one is stored.
  void reject_observation(GuardEvent reason) noexcept;
  /// Mode "fixed rate": acts on the newest stored observation, or returns the safe action when
  /// the input is invalid or stale. Nothing is published before the first observation.
  const StepResult& on_tick(double now) noexcept;

  /// Mode "every observation": between observations, returns the safe action (publish true)
  /// when the input has been stale for longer than the timeout, else publish false.
  const StepResult& on_watchdog(double now) noexcept;

  /// Scores the policy action of the newest step whose result had ood_pending (its observation
  /// and raw action were kept). Returns evaluated false when none is due. Never allocates.
  const OodEvaluation& evaluate_pending_ood() noexcept;

  /// The input's timeline restarted (ROS time jumped): forgets the stored newest observation
  /// (fixed-rate mode) and a pending OOD evaluation, so nothing from the old timeline is acted
  /// on. The last published action stays (hold-last and the rate limit continue from what the
  /// actuator was last sent), and the stale watchdog, on the monotonic clock, keeps running.
  void reset_input() noexcept;

  /// True while no valid observation arrived within the stale timeout (after the first one).
  bool stale(double now) const noexcept;
  const GuardCounters& counters() const { return counters_; }
  /// Duration of the act path (validation to guarded action) of the recent steps.
  const LatencyStatistics& compute_time() const { return compute_time_; }
  /// Newest OOD evaluation.
  double last_ood_log_density() const { return last_ood_log_density_; }
  double last_state_support() const { return last_state_support_; }
  bool out_of_distribution() const { return out_of_distribution_; }
  /// The last published action (action_dim values; zeros before the first one). Needs a
  /// policy.
  const Eigen::VectorXd& last_action() const { return policy_->last_action; }

 private:
  GuardEvent check(const double* values, std::size_t size) const noexcept;
  void act(const double* observation, double now) noexcept;
  void score_ood(const double* observation, const double* action) noexcept;
  void publish_safe(GuardEvent reason) noexcept;
  void finish(bool from_policy) noexcept;
  void begin_step() noexcept;

  SafetyConfig config_;
  PolicySlot slot_;
  ServedPolicy* policy_ = nullptr;  // owned; handed back to the slot when replaced
  GuardCounters counters_;
  LatencyStatistics compute_time_;
  StepResult result_;
  bool have_last_action_ = false;
  bool have_observation_ = false;                 // an observation (valid or not) has arrived
  bool newest_valid_ = false;                     // rate mode: the newest input is usable
  GuardEvent newest_reason_ = GuardEvent::kNone;  // rate mode: why it is not
  double last_valid_time_ = 0.0;
  bool have_valid_ = false;
  bool was_stale_ = false;
  std::uint64_t policy_steps_ = 0;
  double last_ood_log_density_ = 0.0, last_state_support_ = 0.0;
  bool out_of_distribution_ = false;
  bool ood_pending_ = false;
  bool have_ood_time_ = false;
  double last_ood_time_ = 0.0;  // the newest deferred score (ood_max_rate)
  OodEvaluation ood_result_;
};

}  // namespace adr_imitation::serve
