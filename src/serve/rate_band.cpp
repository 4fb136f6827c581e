#include "adr_imitation/serve/rate_band.h"

#include <algorithm>
#include <cstdio>

namespace adr_imitation::serve {

RateBand::RateBand(double expected_rate, double tolerance)
    : expected_rate_(expected_rate),
      tolerance_(tolerance),
      window_(expected_rate > 0.0 ? std::max(1.0, 10.0 / expected_rate) : 1.0) {}

void RateBand::tick(double now) noexcept {
  ++count_;
  if (window_start_ < 0.0) {
    // the first window starts at the first event (the silence before it is the caller's
    // business: a grace period, a dead input)
    window_start_ = now;
    window_count_ = count_;
  }
}

bool RateBand::update(double now, bool judge) noexcept {
  if (window_start_ >= 0.0 && now - window_start_ >= window_) {
    rate_ = static_cast<double>(count_ - window_count_) / (now - window_start_);
    measured_ = true;
    window_start_ = now;
    window_count_ = count_;
  }
  RateState next = state_;
  if (!judge || !(expected_rate_ > 0.0) || !measured_) {
    next = RateState::kUnjudged;
  } else if (rate_ < lower()) {
    next = RateState::kBelow;
  } else if (rate_ > upper()) {
    next = RateState::kAbove;
  } else if (state_ == RateState::kBelow) {
    // back half a tolerance inside the band
    if (rate_ >= expected_rate_ * (1.0 - 0.5 * tolerance_))
      next = RateState::kInside;
  } else if (state_ == RateState::kAbove) {
    if (rate_ <= expected_rate_ * (1.0 + 0.5 * tolerance_))
      next = RateState::kInside;
  } else {
    next = RateState::kInside;
  }
  const bool changed = next != state_;
  state_ = next;
  return changed;
}

std::string RateBand::describe(const std::string& subject, const std::string& parameters) const {
  char text[256];
  switch (state_) {
    case RateState::kBelow:
      std::snprintf(text, sizeof(text),
                    " at %.1f Hz, below the expected %g Hz (the band starts at %g Hz; ", rate_,
                    expected_rate_, lower());
      return subject + text + parameters + ")";
    case RateState::kAbove:
      std::snprintf(text, sizeof(text),
                    " at %.1f Hz, above the expected %g Hz (the band ends at %g Hz; ", rate_,
                    expected_rate_, upper());
      return subject + text + parameters + ")";
    default:
      if (!measured_)
        return subject;
      std::snprintf(text, sizeof(text), " at %.1f Hz", rate_);
      return subject + text;
  }
}

}  // namespace adr_imitation::serve
