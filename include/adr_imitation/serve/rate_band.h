// The rate of a stream of events (observations in, actions out) against the band it is expected
// in, expected_rate * (1 -/+ tolerance) (ROS-free, the clock is the caller's: seconds,
// monotonic). The rate is measured over windows that start at the first event: one second, or
// the time of 10 expected events when that is longer. Leaving the band is judged on one window;
// coming back needs a rate half a tolerance inside the band (hysteresis: a rate at an edge
// does not flap).
//
//   RateBand band(100.0, 0.25);         // the band is [75, 125] Hz
//   band.tick(now);                     // every event (no allocation)
//   if (band.update(now)) log(...);     // a timer, a few times per window; true on a change
//   band.state();                       // kBelow, kInside, kAbove (kUnjudged before a window)
#pragma once

#include <cstdint>
#include <string>

namespace adr_imitation::serve {

/// Where the measured rate is.
enum class RateState : std::uint8_t {
  kUnjudged,  ///< no band (expected rate 0), no complete window yet, or not to be judged yet
  kInside,
  kBelow,  ///< below expected_rate * (1 - tolerance)
  kAbove,  ///< above expected_rate * (1 + tolerance)
};

class RateBand {
 public:
  /// `expected_rate` events per second (0: no band, only the rate is measured); `tolerance` in
  /// [0, 1).
  explicit RateBand(double expected_rate = 0.0, double tolerance = 0.25);

  /// One event at `now`. No allocation (the control path calls it).
  void tick(double now) noexcept;

  /// Measures the rate at `now` when a window is complete and, with `judge`, places it in the
  /// band (without, the state is kUnjudged: a grace period of the caller's). True when state()
  /// changed since the previous call.
  bool update(double now, bool judge = true) noexcept;

  RateState state() const { return state_; }
  /// kBelow or kAbove.
  bool outside() const { return state_ == RateState::kBelow || state_ == RateState::kAbove; }
  /// Events per second over the last complete window (0 before the first one).
  double rate() const { return rate_; }
  /// True once a window was complete.
  bool measured() const { return measured_; }
  /// Events since construction.
  std::uint64_t count() const { return count_; }
  double window() const { return window_; }
  double expected_rate() const { return expected_rate_; }
  double tolerance() const { return tolerance_; }
  /// The band's edges: expected_rate * (1 - tolerance) and expected_rate * (1 + tolerance).
  double lower() const { return expected_rate_ * (1.0 - tolerance_); }
  double upper() const { return expected_rate_ * (1.0 + tolerance_); }

  /// kBelow / kAbove in words: "SUBJECT at 12.0 Hz, below the expected 100 Hz (the band starts
  /// at 75 Hz; PARAMETERS)", "SUBJECT at 140.0 Hz, above the expected 100 Hz (the band ends at
  /// 125 Hz; PARAMETERS)"; otherwise "SUBJECT at 100.0 Hz", or "SUBJECT" before a rate.
  std::string describe(const std::string& subject, const std::string& parameters) const;

 private:
  double expected_rate_;
  double tolerance_;
  double window_;
  std::uint64_t count_ = 0;
  double window_start_ = -1.0;  // < 0: no window yet (before the first event)
  std::uint64_t window_count_ = 0;
  double rate_ = 0.0;
  bool measured_ = false;
  RateState state_ = RateState::kUnjudged;
};

}  // namespace adr_imitation::serve
