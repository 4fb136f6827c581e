#include "adr_imitation/serve/input_monitor.h"

#include <algorithm>
#include <cstdio>

namespace adr_imitation::serve {

InputMonitor::InputMonitor(const InputExpectation& expectation)
    : expectation_(expectation),
      window_(expectation.expected_rate > 0.0 ? std::max(1.0, 10.0 / expectation.expected_rate)
                                              : 1.0) {}

void InputMonitor::start(double now) noexcept {
  if (start_ < 0.0)
    start_ = now;
}

void InputMonitor::tick(double now) noexcept {
  ++count_;
  if (window_start_ < 0.0) {
    // the first window starts at the first observation (the silence before it is the grace
    // period's business)
    window_start_ = now;
    window_count_ = count_;
  }
}

bool InputMonitor::update(double now) noexcept {
  InputState next = state_;
  if (!started()) {
    next = InputState::kWaiting;
  } else if (count_ == 0) {
    const bool expired =
        expectation_.grace_period > 0.0 && now - start_ >= expectation_.grace_period;
    next = expired ? InputState::kNoInput : InputState::kWaiting;
  } else {
    if (now - window_start_ >= window_) {
      rate_ = static_cast<double>(count_ - window_count_) / (now - window_start_);
      rate_measured_ = true;
      window_start_ = now;
      window_count_ = count_;
    }
    const double expected = expectation_.expected_rate;
    const bool judged =
        expected > 0.0 && rate_measured_ && now - start_ >= expectation_.grace_period;
    if (!judged) {
      next = InputState::kOk;
    } else if (rate_ < expected * (1.0 - expectation_.tolerance)) {
      next = InputState::kRateLow;
    } else if (state_ != InputState::kRateLow ||
               rate_ >= expected * (1.0 - 0.5 * expectation_.tolerance)) {
      next = InputState::kOk;  // a low rate ends half a tolerance inside the band
    }
  }
  const bool changed = next != state_;
  state_ = next;
  return changed;
}

std::string InputMonitor::describe(const std::string& source) const {
  char text[256];
  switch (state_) {
    case InputState::kNoInput:
      std::snprintf(text, sizeof(text), " in the %g s since start (observation_grace_period)",
                    expectation_.grace_period);
      return "no observation from " + source + text;
    case InputState::kRateLow:
      std::snprintf(text, sizeof(text),
                    " at %.1f Hz, below the expected %g Hz (the band starts at %g Hz; "
                    "expected_observation_rate, observation_rate_tolerance)",
                    rate_, expectation_.expected_rate,
                    expectation_.expected_rate * (1.0 - expectation_.tolerance));
      return "observations from " + source + text;
    case InputState::kOk:
      if (!rate_measured_)
        return "observations arrive";
      std::snprintf(text, sizeof(text), "observations arrive (%.1f Hz)", rate_);
      return text;
    case InputState::kWaiting:
    default:
      return started() ? "waiting for the first observation" : "not started";
  }
}

}  // namespace adr_imitation::serve
