// The evaluator node: collects episode results, prints and writes the score table, exits.
#include <ros/ros.h>

#include "adr_imitation/ros/evaluator_node.h"
#include "adr_imitation/ros/node_help.h"

namespace {
const char* const kUsage =
    R"(usage: rosrun adr_imitation evaluator_node [_episodes:=10] [_output:=SCORES.csv]
                                             [_NAME:=VALUE ...]
The evaluator node: collects the simulator's episode results, prints and writes the score
table, and exits when the episodes are done (launch/evaluate.launch starts it).
  topics:     adr/episode_result (in)
  parameters: ~episodes, ~output (the CSV written at the end; "" = none), ~label, ~timeout,
              ~end_launch (launch/evaluate.launch shows each); a wrong type or range
              stops the node naming the parameter, an unknown name is reported with the
              nearest known one
)";
}  // namespace

int main(int argc, char** argv) {
  if (adr_imitation::ros_common::print_help_if_asked(argc, argv, kUsage))
    return 0;
  ros::init(argc, argv, "adr_evaluator");
  adr_imitation::ros_eval::EvaluatorNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  return node.run() ? 0 : 1;
}
