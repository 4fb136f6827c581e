// The offline trainer node: all ROS plumbing is in TrainerNode, ingestion and training in
// ingest::run_training_job().
#include <ros/ros.h>

#include "adr_imitation/ros/trainer_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "adr_trainer");
  adr_imitation::ros_trainer::TrainerNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.ok()) {
    ROS_FATAL("adr trainer: %s", node.error().c_str());
    return 1;
  }
  node.spin();
  return 0;
}
