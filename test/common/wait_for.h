// Waiting in the rostests: one helper for every case that polls a condition in wall time (ROS
// time may be simulated and stand still).
#pragma once

#include <ros/time.h>

#include <functional>

namespace adr_imitation::test_support {

/// Polls `done` every `poll` wall seconds until it holds (true) or `seconds` pass; then the last
/// answer of done(). Callbacks are not processed here: the caller's spinner does that.
inline bool wait_for(const std::function<bool()>& done, double seconds, double poll = 0.005) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::WallTime::now() < end) {
    if (done())
      return true;
    ros::WallDuration(poll).sleep();
  }
  return done();
}

}  // namespace adr_imitation::test_support
