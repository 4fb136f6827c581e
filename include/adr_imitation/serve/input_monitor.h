// Watches the arrival of observations against what the input is expected to deliver (ROS-free,
// the clock is the caller's: seconds, monotonic). Three conditions are a warning:
//   - no observation at all within the grace period after start() (a dead input: the server's
//     topic remapped to one nobody publishes, a driver that never came up);
//   - with an expected rate, fewer observations per second than the band's lower edge,
//     expected_rate * (1 - tolerance), over a measurement window (a driver running slow, a
//     congested link, an input that stopped);
//   - or more than its upper edge, expected_rate * (1 + tolerance) (two drivers publishing on
//     one topic, a bag replayed faster than recorded).
// A warning ends when observations arrive again at a rate inside the band (with half the
// tolerance as hysteresis, so a rate at the edge does not flap). The rate and its band are a
// RateBand's (rate_band.h), as the policy server's published actions are.
//
//   InputMonitor monitor({/*grace_period*/ 5.0, /*expected_rate*/ 100.0, /*tolerance*/ 0.25});
//   monitor.start(now);                         // when there is something to serve
//   monitor.tick(now);                          // every observation (control path)
//   if (monitor.update(now)) log(monitor.describe());  // a timer, a few times per second
#pragma once

#include <cstdint>
#include <string>

#include "adr_imitation/serve/rate_band.h"

namespace adr_imitation::serve {

/// What an InputMonitor expects of the observations.
struct InputExpectation {
  /// Seconds after start() without any observation before the input counts as dead (0: never).
  double grace_period = 5.0;
  /// Observations per second the input should deliver (0: no rate band).
  double expected_rate = 0.0;
  /// The band is expected_rate * (1 -/+ tolerance); in [0, 1).
  double tolerance = 0.25;
};

/// The input's condition.
enum class InputState : std::uint8_t {
  kWaiting,   ///< not started, or within the grace period before the first observation
  kOk,        ///< observations arrive (inside the band, when there is one)
  kNoInput,   ///< no observation within the grace period after start()
  kRateLow,   ///< the rate of the last window is below the band's lower edge
  kRateHigh,  ///< the rate of the last window is above the band's upper edge
};

class InputMonitor {
 public:
  explicit InputMonitor(const InputExpectation& expectation = {});

  /// Starts the grace period at `now`; later calls change nothing.
  void start(double now) noexcept;
  bool started() const { return start_ >= 0.0; }

  /// One observation arrived at `now`. No allocation (the control path calls it).
  void tick(double now) noexcept;

  /// Evaluates the input at `now`; true when state() changed since the previous call. Call it
  /// periodically (a few times per window()); a rate is measured once per window.
  bool update(double now) noexcept;

  InputState state() const { return state_; }
  /// kNoInput, kRateLow or kRateHigh.
  bool warning() const {
    return state_ == InputState::kNoInput || state_ == InputState::kRateLow ||
           state_ == InputState::kRateHigh;
  }
  /// Observations per second over the last complete window (0 before the first one).
  double rate() const { return band_.rate(); }
  /// Observations since construction.
  std::uint64_t count() const { return band_.count(); }
  /// The measurement window: 1 s, or the time of 10 expected observations when that is longer.
  double window() const { return band_.window(); }
  const InputExpectation& expectation() const { return expectation_; }

  /// The state in words, for diagnostics and the log; `source` names the input
  /// ("adr_imitation/Observation on /adr/observation"):
  ///   kNoInput  "no observation from SOURCE in the 5 s since start (observation_grace_period)"
  ///   kRateLow  "observations from SOURCE at 12.0 Hz, below the expected 100 Hz (the band
  ///             starts at 75 Hz; expected_observation_rate, observation_rate_tolerance)"
  ///   kRateHigh "observations from SOURCE at 140.0 Hz, above the expected 100 Hz (the band
  ///             ends at 125 Hz; expected_observation_rate, observation_rate_tolerance)"
  ///   kOk       "observations arrive (100.0 Hz)", "observations arrive" before a rate
  ///   kWaiting  "waiting for the first observation", "not started"
  std::string describe(const std::string& source) const;

 private:
  InputExpectation expectation_;
  RateBand band_;        // the observations' rate; judged after the grace period
  double start_ = -1.0;  // start() time, < 0 before
  InputState state_ = InputState::kWaiting;
};

}  // namespace adr_imitation::serve
