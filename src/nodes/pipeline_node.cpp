// The pipeline node: collect -> retrain -> wait for the served model -> start the simulator.
// It is `required` in launch/pipeline.launch: a failed step ends the launch; after success it
// stays up until the evaluator ends the launch.
#include <ros/ros.h>

#include "adr_imitation/ros/node_help.h"
#include "adr_imitation/ros/pipeline_node.h"

namespace {
const char* const kUsage =
    R"(usage: rosrun adr_imitation pipeline_node [_task:=pendulum] [_output_dir:=DIR]
                                            [_NAME:=VALUE ...]
The pipeline node of launch/pipeline.launch: collects bags, calls the trainer's ~retrain,
waits until the policy server serves the new model, then starts the simulator.
  parameters: ~task, ~output_dir, ~demo_episodes, ~suboptimal_behaviour, ~suboptimal_episodes,
              ~seed, ~config_overrides, ~trainer_service, ~active_model_topic,
              ~sim_unpause_service, ~timeout (launch/pipeline.launch shows each); a wrong
              type or range stops the node naming the parameter, an unknown name is
              reported with the nearest known one
)";
}  // namespace

int main(int argc, char** argv) {
  if (adr_imitation::ros_common::print_help_if_asked(argc, argv, kUsage))
    return 0;
  ros::init(argc, argv, "adr_pipeline");
  adr_imitation::ros_pipeline::PipelineNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.ok()) {
    ROS_FATAL("adr pipeline: %s", node.error().c_str());
    return 1;
  }
  if (!node.run())
    return 1;
  ros::spin();
  return 0;
}
