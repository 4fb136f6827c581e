// EvaluatorNode: collects the simulator's episode results for one evaluation run, prints the
// score table and writes it as CSV, then shuts the node down. Launch it with required="true"
// so that a failure ends the whole launch, and with ~end_launch so that a success ends it
// cleanly (without roslaunch's "REQUIRED process has died" banner).
//
// Parameters (private):
//   ~episodes   number of episode results to collect (default 10)
//   ~output     CSV path for the per-episode rows (default "": no file)
//   ~label      what is evaluated, first CSV column and table title (default "policy")
//   ~timeout    wall seconds without a new result before giving up with an error (default 120)
//   ~end_launch after a successful run, ask the parent roslaunch to shut down (SIGINT, as
//               Ctrl-C; default false; evaluate.launch and pipeline.launch set it)
//   ~inline_callbacks  accepted (launch/include/runtime_node.launch sets it for every node)
//               and ignored
// Checked like the policy server's (ros_params::ParameterReader): a value of the wrong type or
// out of range ("~episodes must be >= 1, got 0") is logged (FATAL) at construction and run()
// returns false at once; an unknown private parameter is logged (WARN) with the nearest known
// name.
// Topics: in adr/episode_result (adr_imitation/EpisodeResult).
#pragma once

#include <adr_imitation/EpisodeResult.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <atomic>

#include <string>

#include "adr_imitation/sim/rollout.h"

namespace adr_imitation::ros_eval {

class EvaluatorNode {
 public:
  EvaluatorNode(ros::NodeHandle node, ros::NodeHandle private_node);

  /// False when a parameter is unusable; error() names it, and run() returns false at once.
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  /// Serves the node's own callback queue on the calling thread until the episodes are
  /// collected (true), the timeout passes, ROS shuts down or stop() is called (false).
  bool run();
  /// Asks run() to return (thread-safe).
  void stop() { stop_ = true; }
  /// True once stop() was called.
  bool stopped() const { return stop_; }
  /// With ~end_launch: asks the parent roslaunch to shut the launch down (SIGINT, as Ctrl-C)
  /// and waits up to 30 s for it; nothing when the parent is not roslaunch.
  void end_parent_launch();
  bool end_launch() const { return end_launch_; }

  const sim::EvaluationSummary& summary() const { return summary_; }

 private:
  void on_result(const adr_imitation::EpisodeResult& result);
  bool finish();

  ros::CallbackQueue callback_queue_;  // declared before the subscriber using it
  ros::Subscriber subscriber_;
  std::atomic<bool> stop_{false};
  std::string error_;
  int episodes_ = 10;
  std::string output_;
  std::string label_ = "policy";
  double timeout_ = 120.0;
  bool end_launch_ = false;
  std::string task_;
  sim::EvaluationSummary summary_;
  ros::WallTime last_result_;
};

}  // namespace adr_imitation::ros_eval
