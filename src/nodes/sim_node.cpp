// The MuJoCo simulator node: all ROS plumbing is in SimNode, all simulation in the sim core.
#include <ros/ros.h>

#include "adr_imitation/ros/node_help.h"
#include "adr_imitation/ros/sim_node.h"

namespace {
const char* const kUsage =
    R"(usage: rosrun adr_imitation sim_node [__name:=NAME] [_task:=pendulum] [_mode:=lockstep]
                                       [_NAME:=VALUE ...]
The MuJoCo simulator node: a built-in task or an MJCF model with a YAML task, in lockstep (one
step per answered observation) or real time; publishes /clock (with /use_sim_time), tf, joint
states, markers and episode results.
  topics:     adr/observation (out), adr/action and adr/command (in), adr/episode_result,
              joint_states, adr/sim/markers, adr/sim/real_time_factor, tf, /clock
  services:   ~reset, ~pause, ~unpause, ~step
  parameters: ~task, ~mode (lockstep|realtime), ~lockstep_timeout, ~real_time_factor,
              ~auto_reset, ~seed, ~max_episode_steps, ~max_episodes, ~max_control_steps,
              ~start_paused, ~tf_every, ~markers_every, ~behaviour_label,
              ~inline_callbacks, ~wait_for_result_subscribers, ~realtime_priority
              (realtime mode: the loop SCHED_FIFO), ~realtime_required
              (config/sim_node.yaml documents each; a wrong type or range stops the
              node naming the parameter, an unknown name is reported with the nearest known one)
)";
}  // namespace

int main(int argc, char** argv) {
  if (adr_imitation::ros_common::print_help_if_asked(argc, argv, kUsage))
    return 0;
  ros::init(argc, argv, "adr_sim");
  adr_imitation::ros_sim::SimNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.ok()) {
    ROS_FATAL("adr sim: %s", node.error().c_str());
    return 1;
  }
  node.run();
  return 0;
}
