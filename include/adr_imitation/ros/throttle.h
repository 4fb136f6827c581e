// Wall-clock throttling of the nodes' repeated warnings. ROS_*_THROTTLE follows ROS time, which
// with /use_sim_time may stand still (a paused simulator, a bag at its end) or race (lockstep
// runs far faster than real time); these warnings are for a person reading the log, at most
// one per `period` wall seconds.
//
//   ros::WallTime last_warning;                 // one per kind of warning
//   if (throttle(last_warning, 1.0)) ROS_WARN("...");
#pragma once

#include <ros/time.h>

namespace adr_imitation::ros_common {

/// True (and `last` set to now) when `last` is zero or at least `period` wall seconds ago.
bool throttle(ros::WallTime& last, double period);

}  // namespace adr_imitation::ros_common
