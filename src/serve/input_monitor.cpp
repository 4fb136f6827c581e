#include "adr_imitation/serve/input_monitor.h"

#include <cstdio>

namespace adr_imitation::serve {

InputMonitor::InputMonitor(const InputExpectation& expectation)
    : expectation_(expectation), band_(expectation.expected_rate, expectation.tolerance) {}

void InputMonitor::start(double now) noexcept {
  if (start_ < 0.0)
    start_ = now;
}

void InputMonitor::tick(double now) noexcept {
  band_.tick(now);
}

bool InputMonitor::update(double now) noexcept {
  InputState next = state_;
  if (!started()) {
    next = InputState::kWaiting;
  } else if (band_.count() == 0) {
    const bool expired =
        expectation_.grace_period > 0.0 && now - start_ >= expectation_.grace_period;
    next = expired ? InputState::kNoInput : InputState::kWaiting;
  } else {
    band_.update(now, now - start_ >= expectation_.grace_period);
    switch (band_.state()) {
      case RateState::kBelow:
        next = InputState::kRateLow;
        break;
      case RateState::kAbove:
        next = InputState::kRateHigh;
        break;
      default:
        next = InputState::kOk;  // inside the band, or no band (yet)
        break;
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
    case InputState::kRateHigh:
      return band_.describe("observations from " + source,
                            "expected_observation_rate, observation_rate_tolerance");
    case InputState::kOk:
      if (!band_.measured())
        return "observations arrive";
      std::snprintf(text, sizeof(text), "observations arrive (%.1f Hz)", band_.rate());
      return text;
    case InputState::kWaiting:
    default:
      return started() ? "waiting for the first observation" : "not started";
  }
}

}  // namespace adr_imitation::serve
