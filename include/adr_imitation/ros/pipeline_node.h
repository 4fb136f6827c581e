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
#pragma once

#include <ros/ros.h>

#include <string>
#include <vector>

namespace adr_imitation::ros_pipeline {

class PipelineNode {
 public:
  PipelineNode(ros::NodeHandle node, ros::NodeHandle private_node);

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
  std::string task_, output_dir_, suboptimal_behaviour_;
  int demo_episodes_ = 5, suboptimal_episodes_ = 40, seed_ = 1;
  std::vector<std::string> config_overrides_;
  std::string trainer_service_, active_model_topic_, sim_unpause_service_;
  double timeout_ = 60.0;
};

}  // namespace adr_imitation::ros_pipeline
