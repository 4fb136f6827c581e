// The offline trainer node: all ROS plumbing is in TrainerNode, ingestion and training in
// ingest::run_training_job().
#include <ros/ros.h>

#include "adr_imitation/ros/node_help.h"
#include "adr_imitation/ros/trainer_node.h"

namespace {
const char* const kUsage =
    R"(usage: rosrun adr_imitation trainer_node [_output_dir:=DIR] [_preset:=quick]
                                           [_NAME:=VALUE ...]
The offline trainer node: ingests demonstration and suboptimal bags by a data spec, trains the
density models and the policy, writes one model file and announces it.
  services:   ~retrain (adr_imitation/Retrain), ~cancel (std_srvs/Trigger)
  action:     ~train (adr_imitation/Train): feedback while training, cancel = stop
  topics:     ~progress (adr_imitation/TrainingProgress), ~model_updates (latched)
  parameters: ~output_dir, ~data_spec, ~preset, ~config, ~config_overrides,
              ~demonstration_bags, ~suboptimal_bags, ~progress_rate (docs/training.md);
              a wrong type or range stops the node naming the parameter, an unknown name
              is reported with the nearest known one
)";
}  // namespace

int main(int argc, char** argv) {
  if (adr_imitation::ros_common::print_help_if_asked(argc, argv, kUsage))
    return 0;
  ros::init(argc, argv, "adr_trainer");
  adr_imitation::ros_trainer::TrainerNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.ok()) {
    ROS_FATAL("adr trainer: %s", node.error().c_str());
    return 1;
  }
  node.spin();
  return 0;
}
