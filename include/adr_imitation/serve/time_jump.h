// Detection of ROS time jumps (ROS-free): a simulator restart or a second `rosbag play --clock`
// sends the clock backwards, a skipped bag section sends it forwards. Like tf2's listener and
// robot_localization, the server checks the clock at every observation and on a timer, and
// resets its time-dependent state when it moved back (or forward by more than a threshold).
//
// A backward step is a jump wherever it is seen. A forward jump is judged only between two
// consecutive observations: a lockstep simulator advances sim time hundreds of times faster
// than wall time, so a check on a wall-clock timer would see normal progress as a jump. Between
// two observations the clock moves by one control period at any real-time factor.
#pragma once

#include <cstdint>

namespace adr_imitation::serve {

enum class TimeJump : std::uint8_t { kNone, kBackward, kForward };

class TimeJumpDetector {
 public:
  /// `forward_threshold` seconds: a forward step of the clock between two consecutive
  /// observations larger than this, beyond the monotonic time elapsed between them, is a jump
  /// (0: only backward steps are).
  explicit TimeJumpDetector(double forward_threshold = 0.0)
      : forward_threshold_(forward_threshold) {}

  /// Compares the clock `ros_now` (seconds) with the previous check made at monotonic time
  /// `steady_now`. `at_observation`: the check is made on an observation's arrival (forward
  /// jumps are judged against the previous such check); false for a timer's check, which
  /// detects backward steps only. A zero clock (sim time before the first /clock message) is
  /// ignored.
  TimeJump update(double ros_now, double steady_now, bool at_observation = true) noexcept {
    if (ros_now == 0.0)
      return TimeJump::kNone;
    TimeJump jump = TimeJump::kNone;
    if (have_ && ros_now < last_ros_) {
      jump = TimeJump::kBackward;
      ++backward_;
    } else if (at_observation && have_observation_ && forward_threshold_ > 0.0 &&
               (ros_now - last_observation_ros_) - (steady_now - last_observation_steady_) >
                   forward_threshold_) {
      jump = TimeJump::kForward;
      ++forward_;
    }
    if (jump != TimeJump::kNone) {
      last_jump_from_ = jump == TimeJump::kBackward ? last_ros_ : last_observation_ros_;
      last_jump_to_ = ros_now;
      // a backward jump starts a new timeline: the next observation's step is measured from
      // here, not from the old timeline's last observation
      have_observation_ = false;
    }
    have_ = true;
    last_ros_ = ros_now;
    if (at_observation) {
      have_observation_ = true;
      last_observation_ros_ = ros_now;
      last_observation_steady_ = steady_now;
    }
    return jump;
  }

  std::uint64_t backward_jumps() const { return backward_; }
  std::uint64_t forward_jumps() const { return forward_; }
  /// The clock before and after the newest jump (seconds).
  double last_jump_from() const { return last_jump_from_; }
  double last_jump_to() const { return last_jump_to_; }

 private:
  double forward_threshold_;
  bool have_ = false, have_observation_ = false;
  double last_ros_ = 0.0;
  double last_observation_ros_ = 0.0, last_observation_steady_ = 0.0;
  double last_jump_from_ = 0.0, last_jump_to_ = 0.0;
  std::uint64_t backward_ = 0, forward_ = 0;
};

}  // namespace adr_imitation::serve
