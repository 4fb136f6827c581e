// The evaluator node: collects episode results, prints and writes the score table, exits.
#include <ros/ros.h>

#include "adr_imitation/ros/evaluator_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "adr_evaluator");
  adr_imitation::ros_eval::EvaluatorNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  return node.run() ? 0 : 1;
}
