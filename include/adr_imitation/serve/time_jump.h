// Detection of ROS time jumps (ROS-free): a simulator restart or a second `rosbag play --clock`
// sends the clock backwards, a skipped bag section sends it forwards. Like tf2's listener and
// robot_localization, the server checks the clock at every observation and on a timer, and
// resets its time-dependent state when it moved back (or forward by more than a threshold).
#pragma once

#include <cstdint>

namespace adr_imitation::serve {

enum class TimeJump : std::uint8_t { kNone, kBackward, kForward };

class TimeJumpDetector {
 public:
  /// `forward_threshold` seconds: a forward step of the clock larger than this, beyond the
  /// monotonic time elapsed since the previous check, is a jump (0: only backward steps are).
  explicit TimeJumpDetector(double forward_threshold = 0.0)
      : forward_threshold_(forward_threshold) {}

  /// Compares the clock `ros_now` (seconds) with the previous check made at monotonic time
  /// `steady_now`. A zero clock (sim time before the first /clock message) is ignored.
  TimeJump update(double ros_now, double steady_now) noexcept {
    if (ros_now == 0.0)
      return TimeJump::kNone;
    TimeJump jump = TimeJump::kNone;
    if (have_) {
      const double step = ros_now - last_ros_;
      if (step < 0.0) {
        jump = TimeJump::kBackward;
        ++backward_;
      } else if (forward_threshold_ > 0.0 &&
                 step - (steady_now - last_steady_) > forward_threshold_) {
        jump = TimeJump::kForward;
        ++forward_;
      }
      if (jump != TimeJump::kNone) {
        last_jump_from_ = last_ros_;
        last_jump_to_ = ros_now;
      }
    }
    have_ = true;
    last_ros_ = ros_now;
    last_steady_ = steady_now;
    return jump;
  }

  std::uint64_t backward_jumps() const { return backward_; }
  std::uint64_t forward_jumps() const { return forward_; }
  /// The clock before and after the newest jump (seconds).
  double last_jump_from() const { return last_jump_from_; }
  double last_jump_to() const { return last_jump_to_; }

 private:
  double forward_threshold_;
  bool have_ = false;
  double last_ros_ = 0.0, last_steady_ = 0.0;
  double last_jump_from_ = 0.0, last_jump_to_ = 0.0;
  std::uint64_t backward_ = 0, forward_ = 0;
};

}  // namespace adr_imitation::serve
