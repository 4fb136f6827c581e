#include "adr_imitation/ros/throttle.h"

namespace adr_imitation::ros_common {

bool throttle(ros::WallTime& last, double period) {
  const ros::WallTime now = ros::WallTime::now();
  if (!last.isZero() && (now - last).toSec() < period)
    return false;
  last = now;
  return true;
}

}  // namespace adr_imitation::ros_common
