// A minimal C++ policy for tests and benchmarks: answers every observation at once with a
// constant action (Action message with the observation's stamp, or Float64MultiArray).
// Params: ~action_dim (1), ~value (0.0), ~nan_every (0 = never; else every N-th answer is NaN),
//         ~use_command (false: adr/action; true: adr/command).
#include <adr_imitation/Action.h>
#include <adr_imitation/Observation.h>
#include <ros/ros.h>
#include <std_msgs/Float64MultiArray.h>

#include <limits>

#include "adr_imitation/ros/node_help.h"

namespace {
const char* const kUsage = R"(usage: rosrun adr_imitation sim_responder [_NAME:=VALUE ...]
A minimal policy node for tests and benchmarks: answers every observation at once with a
constant action.
  topics:     adr/observation (in), adr/action or adr/command (out)
  parameters: ~action_dim (1), ~value (0.0), ~nan_every (0: never NaN), ~use_command (false)
  example:    rosrun adr_imitation sim_responder _action_dim:=2 _value:=0.5
)";
}  // namespace

int main(int argc, char** argv) {
  if (adr_imitation::ros_common::print_help_if_asked(argc, argv, kUsage))
    return 0;
  ros::init(argc, argv, "sim_responder");
  ros::NodeHandle node, private_node("~");
  int action_dim = 1, nan_every = 0;
  double value = 0.0;
  bool use_command = false;
  private_node.param("action_dim", action_dim, action_dim);
  private_node.param("nan_every", nan_every, nan_every);
  private_node.param("value", value, value);
  private_node.param("use_command", use_command, use_command);
  ros::Publisher action_pub = node.advertise<adr_imitation::Action>("adr/action", 10);
  ros::Publisher command_pub = node.advertise<std_msgs::Float64MultiArray>("adr/command", 10);
  adr_imitation::Action action;
  std_msgs::Float64MultiArray command;
  action.data.assign(action_dim, value);
  command.data.assign(action_dim, value);
  long answers = 0;
  auto on_observation = [&](const adr_imitation::Observation::ConstPtr& observation) {
    ++answers;
    const double v = nan_every > 0 && answers % nan_every == 0
                         ? std::numeric_limits<double>::quiet_NaN()
                         : value;
    if (use_command) {
      command.data.assign(action_dim, v);
      command_pub.publish(command);
    } else {
      action.header.stamp = observation->header.stamp;
      action.observation_stamp = observation->header.stamp;
      action.data.assign(action_dim, v);
      action_pub.publish(action);
    }
  };
  ros::Subscriber sub = node.subscribe<adr_imitation::Observation>(
      "adr/observation", 10, on_observation, ros::VoidConstPtr(),
      ros::TransportHints().tcpNoDelay());
  ros::spin();
  return 0;
}
