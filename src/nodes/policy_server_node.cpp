// The policy server node (see include/adr_imitation/ros/policy_server.h and
// config/policy_server_template.yaml).
#include <ros/ros.h>

#include "adr_imitation/ros/node_help.h"
#include "adr_imitation/ros/policy_server.h"

namespace {
const char* const kUsage =
    R"(usage: rosrun adr_imitation policy_server_node _model_path:=MODEL.adr [_NAME:=VALUE ...]
The policy server: loads a model file, composes observations by the model's data spec and
publishes actions; hot-reloads announced models; guards against NaN, stale and out-of-range
input; diagnostics and dynamic_reconfigure.
  services:   ~load_policy (adr_imitation/LoadPolicy)
  topics:     the data spec's observation topics (in), adr/action or adr/command (out),
              adr_trainer/model_updates (in), ~active_model (latched), ~ood, /diagnostics
  parameters: ~model_path (the model served from the start; without it the server waits for
              ~load_policy or an announcement), and every other one documented in
              config/policy_server_template.yaml, e.g. _stale_timeout:=0.5
              _observation_grace_period:=5.0; an unknown name is reported with the nearest
              known one; ~realtime_priority (1-99) runs the act path SCHED_FIFO with locked
              memory (docs/serving.md)
)";
}  // namespace

int main(int argc, char** argv) {
  if (adr_imitation::ros_common::print_help_if_asked(argc, argv, kUsage))
    return 0;
  ros::init(argc, argv, "policy_server");
  adr_imitation::ros_serve::PolicyServerNode server(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!server.ok()) {
    ROS_FATAL("adr policy server: %s", server.error().c_str());
    return 1;
  }
  server.spin();
  return 0;
}
