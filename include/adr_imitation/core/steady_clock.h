// The monotonic clock in seconds, for durations and deadlines that must not follow ROS time
// or jumps of the wall clock (the control path's latency, watchdogs, progress lines).
#pragma once

#include <chrono>

namespace adr_imitation::core {

/// Seconds of std::chrono::steady_clock since its epoch (only differences are meaningful).
inline double steady_seconds() noexcept {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace adr_imitation::core
