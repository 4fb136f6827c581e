// The MuJoCo simulator node: all ROS plumbing is in SimNode, all simulation in the sim core.
#include <ros/ros.h>

#include "adr_imitation/ros/sim_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "adr_sim");
  adr_imitation::ros_sim::SimNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.ok()) {
    ROS_FATAL("adr sim: %s", node.error().c_str());
    return 1;
  }
  node.run();
  return 0;
}
