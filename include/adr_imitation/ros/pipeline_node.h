// PipelineNode: drives the whole product in one roslaunch (launch/pipeline.launch). It
//   1. collects a demonstration bag and a suboptimal bag from the task with scripted behaviours
//      (the same code as the `collect` tool),
//   2. asks the trainer node to train on them (~retrain service of adr_trainer, blocking),
//   3. waits until the policy server reports the new model as active (its latched
//      ~active_model topic; the trainer's ~model_updates topic made it load the model),
//   4. unpauses the simulator (started paused, lockstep), whose episodes the evaluator scores;
//      the evaluator ends the launch when it has its episodes.
//
// Parameters (private):
//   ~task                  built-in task or task YAML (default "pendulum")
//   ~output_dir            where bags and the model go (default "/tmp/adr_pipeline")
//   ~demo_episodes         noisy-expert demonstrations (default 5)
//   ~suboptimal_behaviour  behaviour of the auxiliary data (default "mixture")
//   ~suboptimal_episodes   (default 40)
//   ~seed                  collection seed (default 1)
//   ~config_overrides      list of "key=value" sent with ~retrain (default [])
//   ~trainer_service       (default "/adr_trainer/retrain")
//   ~active_model_topic    (default "/policy_server/active_model")
//   ~sim_unpause_service   (default "/adr_sim/unpause")
//   ~timeout               wall seconds to wait for each service / the model (default 60)
// Checked like the policy server's (ros_params::ParameterReader): a value of the wrong type or
// out of range stops the node (error() names the parameter: "~demo_episodes must be an
// integer, got a string ('many')"); an unknown private parameter is logged (WARN) with the
// nearest known name.
#pragma once

#include <ros/ros.h>

#include <string>
#include <vector>

namespace adr_imitation::ros_pipeline {

class PipelineNode {
 public:
  PipelineNode(ros::NodeHandle node, ros::NodeHandle private_node);

  /// False when a parameter is unusable (error() names it): do not run().
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  /// Runs the four steps; false (with a ROS_ERROR naming the step) when one fails.
  bool run();

 private:
  bool collect(const std::string& behaviour, long long episodes, std::uint64_t seed,
               const std::string& path);
  bool train(const std::string& demo_bag, const std::string& suboptimal_bag,
             std::string* model_path);
  bool wait_for_active_model(const std::string& model_path);
  bool unpause_simulator();

  ros::NodeHandle node_;
  std::string error_;
  std::string task_ = "pendulum", output_dir_ = "/tmp/adr_pipeline";
  std::string suboptimal_behaviour_ = "mixture";
  int demo_episodes_ = 5, suboptimal_episodes_ = 40, seed_ = 1;
  std::vector<std::string> config_overrides_;
  std::string trainer_service_ = "/adr_trainer/retrain";
  std::string active_model_topic_ = "/policy_server/active_model";
  std::string sim_unpause_service_ = "/adr_sim/unpause";
  double timeout_ = 60.0;
};

}  // namespace adr_imitation::ros_pipeline
