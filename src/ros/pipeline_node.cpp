#include "adr_imitation/ros/pipeline_node.h"

#include <adr_imitation/Retrain.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <sys/stat.h>

#include <mutex>

#include "adr_imitation/ros/parameter_reader.h"
#include "adr_imitation/ros/sim_bag_writer.h"

namespace adr_imitation::ros_pipeline {

namespace {
// how long the server's active-model topic may have no publisher before the run fails
constexpr double kServerAbsentSeconds = 15.0;
}  // namespace

PipelineNode::PipelineNode(ros::NodeHandle node, ros::NodeHandle private_node) : node_(node) {
  // parameters: each problem names its parameter; an unknown name is reported with the nearest
  // known one
  ros_params::ParameterReader p(private_node);
  p.get("task", &task_);
  p.get("output_dir", &output_dir_);
  p.get("demo_episodes", &demo_episodes_);
  p.require_at_least("demo_episodes", demo_episodes_, 1);
  p.get("suboptimal_behaviour", &suboptimal_behaviour_);
  p.get("suboptimal_episodes", &suboptimal_episodes_);
  p.require_at_least("suboptimal_episodes", suboptimal_episodes_, 0);
  p.get("seed", &seed_);
  p.require_at_least("seed", seed_, 0);
  p.get_list("config_overrides", &config_overrides_);
  p.get("trainer_service", &trainer_service_);
  p.get("active_model_topic", &active_model_topic_);
  p.get("sim_unpause_service", &sim_unpause_service_);
  p.get("timeout", &timeout_);
  p.require_at_least("timeout", timeout_, 0.0, true, " s");
  if (!p.ok()) {
    error_ = p.error();
    return;
  }
  for (const auto& line : p.unknown_reports())
    ROS_WARN("adr pipeline: %s", line.c_str());
}

bool PipelineNode::run() {
  ::mkdir(output_dir_.c_str(), 0755);
  const std::string demo_bag = output_dir_ + "/" + task_ + "_demo.bag";
  const std::string suboptimal_bag = output_dir_ + "/" + task_ + "_suboptimal.bag";
  std::string model_path;
  return collect("noisy_expert", demo_episodes_, seed_, demo_bag) &&
         collect(suboptimal_behaviour_, suboptimal_episodes_, seed_ + 50000, suboptimal_bag) &&
         train(demo_bag, suboptimal_bag, &model_path) && wait_for_active_model(model_path) &&
         unpause_simulator();
}

bool PipelineNode::collect(const std::string& behaviour, long long episodes, std::uint64_t seed,
                           const std::string& path) {
  ros_sim::CollectRequest request;
  request.task = task_;
  request.behaviour = behaviour;
  request.episodes = episodes;
  request.seed = seed;
  request.output = path;
  const ros_sim::CollectResult result = ros_sim::collect_bag(request);
  if (!result.ok) {
    ROS_ERROR("adr pipeline: collect %s: %s", behaviour.c_str(), result.error.c_str());
    return false;
  }
  ROS_INFO("adr pipeline: 1/4 collected %lld %s episodes (score %.1f) into %s", episodes,
           behaviour.c_str(), result.summary.mean_score, path.c_str());
  return true;
}

bool PipelineNode::train(const std::string& demo_bag, const std::string& suboptimal_bag,
                         std::string* model_path) {
  if (!ros::service::waitForService(trainer_service_, ros::Duration(timeout_))) {
    ROS_ERROR("adr pipeline: the trainer service %s did not appear within %.0f s",
              trainer_service_.c_str(), timeout_);
    return false;
  }
  adr_imitation::Retrain call;
  call.request.demonstration_bags = {demo_bag};
  call.request.suboptimal_bags = {suboptimal_bag};
  call.request.config_overrides = config_overrides_;
  call.request.output_path = output_dir_ + "/" + task_ + ".adr";
  ROS_INFO("adr pipeline: 2/4 training (watch rostopic echo /adr_trainer/progress)");
  if (!ros::service::call(trainer_service_, call) || !call.response.success) {
    ROS_ERROR("adr pipeline: training failed: %s", call.response.message.c_str());
    return false;
  }
  *model_path = call.response.model_path;
  ROS_INFO("adr pipeline: 2/4 %s", call.response.message.c_str());
  return true;
}

bool PipelineNode::wait_for_active_model(const std::string& model_path) {
  std::mutex mutex;
  std::string active;
  ros::Subscriber subscriber = node_.subscribe<std_msgs::String>(
      active_model_topic_, 1, [&](const std_msgs::String::ConstPtr& message) {
        std::lock_guard<std::mutex> lock(mutex);
        active = message->data;
      });
  const ros::WallTime start = ros::WallTime::now();
  const ros::WallTime deadline = start + ros::WallDuration(timeout_);
  // a server that failed to start (a refused parameter or model) publishes nothing: say so
  // instead of waiting for the whole timeout
  ros::WallTime last_publisher = start;
  while (ros::ok() && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (active == model_path) {
        ROS_INFO("adr pipeline: 3/4 the policy server serves %s", model_path.c_str());
        return true;
      }
    }
    const ros::WallTime now = ros::WallTime::now();
    if (subscriber.getNumPublishers() > 0)
      last_publisher = now;
    else if ((now - last_publisher).toSec() > kServerAbsentSeconds) {
      ROS_ERROR(
          "adr pipeline: no policy server publishes %s (for %.0f s): it failed to start or "
          "has stopped; see its log",
          subscriber.getTopic().c_str(), kServerAbsentSeconds);
      return false;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> lock(mutex);
  ROS_ERROR(
      "adr pipeline: the policy server did not report %s on %s within %.0f s (it serves "
      "'%s'; it may have refused the model, see its log)",
      model_path.c_str(), active_model_topic_.c_str(), timeout_, active.c_str());
  return false;
}

bool PipelineNode::unpause_simulator() {
  std_srvs::Trigger trigger;
  if (!ros::service::waitForService(sim_unpause_service_, ros::Duration(timeout_)) ||
      !ros::service::call(sim_unpause_service_, trigger) || !trigger.response.success) {
    ROS_ERROR("adr pipeline: cannot unpause the simulator (%s): %s", sim_unpause_service_.c_str(),
              trigger.response.message.c_str());
    return false;
  }
  ROS_INFO("adr pipeline: 4/4 simulator running; the evaluator reports the score");
  return true;
}

}  // namespace adr_imitation::ros_pipeline
