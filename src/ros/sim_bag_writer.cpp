#include "adr_imitation/ros/sim_bag_writer.h"

#include <adr_imitation/Action.h>
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <rosbag/bag.h>
#include <std_msgs/Float64MultiArray.h>
#include <tf2_msgs/TFMessage.h>

#include <functional>

#include "adr_imitation/ros/robot_topics.h"
#include "adr_imitation/ros/sim_ros.h"
#include "adr_imitation/sim/behaviour.h"
#include "adr_imitation/sim/builtin_tasks.h"

namespace adr_imitation::ros_sim {

CollectResult collect_bag(const CollectRequest& request) {
  CollectResult result;
  auto loaded = sim::Environment::load(sim::builtin_task_path(request.task));
  if (!loaded.ok()) {
    result.error = loaded.error;
    return result;
  }
  sim::Environment& env = *loaded.env;
  if (request.max_episode_steps > 0)
    env.set_max_episode_steps(request.max_episode_steps);
  std::string error;
  auto behaviour = sim::make_behaviour(request.behaviour, env, error);
  if (!behaviour) {
    result.error = error;
    return result;
  }

  rosbag::Bag bag;
  try {
    bag.open(request.output, rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    result.error = "cannot write bag '" + request.output + "': " + e.what();
    return result;
  }

  // preallocated messages, refilled every step
  adr_imitation::Observation observation_msg;
  adr_imitation::Action action_msg;
  std_msgs::Float64MultiArray command_msg;
  sensor_msgs::JointState joint_msg;
  tf2_msgs::TFMessage tf_msg;
  ros_sim::init_joint_state(env, joint_msg);
  ros_sim::init_body_transforms(env, tf_msg.transforms);
  const ros::Duration period(env.control_period());
  ros::Time episode_start = ros_sim::sim_time_origin();
  // a task that publishes like a real robot: its standard topics too, and its robot frames on
  // /tf instead of the world -> body transforms
  std::unique_ptr<RobotTopics> robot = RobotTopics::create(env, &error);
  if (!error.empty()) {
    result.error = env.task_name() + ": " + error;
    return result;
  }
  geometry_msgs::Twist twist_msg;
  const bool twist_command =
      robot && robot->spec().command && robot->spec().command->type == "geometry_msgs/Twist";
  bool static_written = false;

  sim::EvaluationSummary& summary = result.summary;
  try {
    for (long long e = 0; e < request.episodes; ++e) {
      const auto on_step = [&](const sim::Environment& env_now, const Eigen::VectorXd& observation,
                               const Eigen::VectorXd& action, const sim::StepResult&) {
        // the observation and state this action answered were at step k - 1
        const ros::Time t = episode_start + period * (env_now.episode_step() - 1);
        ros_sim::fill_observation(observation, t, observation_msg);
        bag.write("/adr/observation", t, observation_msg);
        action_msg.header.stamp = t;
        action_msg.observation_stamp = t;
        action_msg.data.assign(action.data(), action.data() + action.size());
        bag.write("/adr/action", t, action_msg);
        command_msg.data = action_msg.data;
        bag.write("/adr/command", t, command_msg);
        if (twist_command) {
          robot->twist_of(action, &twist_msg);
          bag.write(robot->spec().command->topic, t, twist_msg);
        } else if (robot && robot->spec().command) {
          bag.write(robot->spec().command->topic, t, command_msg);  // a group command
        }
      };
      // joint states and tf describe the state the observation was taken in: record them
      // before each step through a thin behaviour wrapper
      struct Recorder : sim::Behaviour {
        sim::Behaviour* inner;
        std::function<void(const sim::Environment&)> before;
        const std::string& name() const override { return inner->name(); }
        void reset(std::uint64_t s) override { inner->reset(s); }
        void act(const sim::Environment& env_now, const Eigen::VectorXd& observation,
                 Eigen::VectorXd& action) override {
          before(env_now);
          inner->act(env_now, observation, action);
        }
      } recorder;
      recorder.inner = behaviour.get();
      recorder.before = [&](const sim::Environment& env_now) {
        const ros::Time t = episode_start + period * env_now.episode_step();
        ros_sim::update_joint_state(env_now, t, joint_msg);
        bag.write("/joint_states", t, joint_msg);
        if (robot) {
          robot->update(env_now, t);
          if (!robot->static_transforms().transforms.empty() && !static_written) {
            bag.write("/tf_static", t, robot->static_transforms());  // latched: once
            static_written = true;
          }
          if (request.write_tf)
            bag.write("/tf", t, robot->dynamic_transforms());
          if (robot->has_imu())
            bag.write(robot->spec().imu->topic, t, robot->imu());
          if (robot->has_laser_scan())
            bag.write(robot->spec().laser_scan->topic, t, robot->laser_scan());
          if (robot->has_odometry())  // last: the data spec's trigger
            bag.write(robot->spec().odometry->topic, t, robot->odometry());
        } else if (request.write_tf) {
          ros_sim::update_body_transforms(env_now, t, tf_msg.transforms);
          bag.write("/tf", t, tf_msg);
        }
      };
      auto episode =
          sim::run_episode(env, recorder, request.seed + static_cast<std::uint64_t>(e), on_step);
      const ros::Time end = episode_start + period * env.episode_step();
      bag.write(
          "/adr/episode_result", end,
          ros_sim::make_episode_result(env, static_cast<std::uint32_t>(e), episode.behaviour, end));
      summary.episodes.push_back(episode);
      episode_start = end + period;
    }
    bag.close();
  } catch (const std::exception& e) {
    result.error = "writing '" + request.output + "' failed: " + e.what();
    return result;
  }
  sim::summarize(summary);
  result.task_name = env.task_name();
  result.ok = true;
  return result;
}

}  // namespace adr_imitation::ros_sim
