// The policy server node (see include/adr_imitation/ros/policy_server.h and
// config/policy_server_template.yaml).
#include <ros/ros.h>

#include "adr_imitation/ros/policy_server.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "policy_server");
  adr_imitation::ros_serve::PolicyServerNode server(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!server.ok()) {
    ROS_FATAL("adr policy server: %s", server.error().c_str());
    return 1;
  }
  server.spin();
  return 0;
}
