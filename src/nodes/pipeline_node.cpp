// The pipeline node: collect -> retrain -> wait for the served model -> start the simulator.
// It is `required` in launch/pipeline.launch: a failed step ends the launch; after success it
// stays up until the evaluator ends the launch.
#include <ros/ros.h>

#include "adr_imitation/ros/pipeline_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "adr_pipeline");
  adr_imitation::ros_pipeline::PipelineNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.run())
    return 1;
  ros::spin();
  return 0;
}
