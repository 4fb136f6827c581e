// collect: runs a task with a behaviour for N seeded episodes and writes a rosbag (no roscore).
//
//   collect --task pendulum --behaviour expert --episodes 10 --seed 0 --output demos.bag
//           [--no-tf] [--max-episode-steps N]
//
// Topics (simulated time, starting at 1.0 s, monotonic across episodes):
//   /adr/observation     adr_imitation/Observation    one per control step, stamp t
//   /adr/action          adr_imitation/Action         answer to it, stamp t, observation_stamp t
//   /adr/command         std_msgs/Float64MultiArray   the same action (ros_control convention)
//   /joint_states        sensor_msgs/JointState       hinge/slide joints at t
//   /tf                  tf2_msgs/TFMessage           world -> every body at t (unless --no-tf)
//   /adr/episode_result  adr_imitation/EpisodeResult  at the end of every episode
// The terminal observation of an episode (which no action answers) is not written; the next
// episode starts one control period after the last step of the previous one.
#include <adr_imitation/Action.h>
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <rosbag/bag.h>
#include <std_msgs/Float64MultiArray.h>
#include <tf2_msgs/TFMessage.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "adr_imitation/ros/sim_ros.h"
#include "adr_imitation/sim/behaviour.h"
#include "adr_imitation/sim/builtin_tasks.h"
#include "adr_imitation/sim/rollout.h"

namespace {

using namespace adr_imitation;

void usage(const char* program) {
  std::fprintf(stderr,
               "usage: %s --task <name|task.yaml> --output <file.bag> [--behaviour <name>]\n"
               "          [--episodes N] [--seed S] [--max-episode-steps N] [--no-tf]\n"
               "  behaviours: expert, noisy_expert, degraded, random, mixture (default expert)\n"
               "  built-in tasks: pendulum, cartpole, reacher\n",
               program);
}

bool parse_number(const std::string& text, long long& value) {
  char* end = nullptr;
  value = std::strtoll(text.c_str(), &end, 10);
  return !text.empty() && *end == '\0';
}

}  // namespace

int main(int argc, char** argv) {
  std::string task, output, behaviour_name = "expert";
  long long episodes = 1, seed = 0, max_steps = 0;
  bool write_tf = true;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](const char* what) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "collect: %s needs a value\n", what);
        std::exit(2);
      }
      return argv[++i];
    };
    auto number = [&](const char* what, long long& out, long long minimum) {
      const std::string text = value(what);
      if (!parse_number(text, out) || out < minimum) {
        std::fprintf(stderr, "collect: %s must be an integer >= %lld, got '%s'\n", what, minimum,
                     text.c_str());
        std::exit(2);
      }
    };
    if (arg == "--task") {
      task = value("--task");
    } else if (arg == "--output") {
      output = value("--output");
    } else if (arg == "--behaviour" || arg == "--behavior") {
      behaviour_name = value("--behaviour");
    } else if (arg == "--episodes") {
      number("--episodes", episodes, 1);
    } else if (arg == "--seed") {
      number("--seed", seed, 0);
    } else if (arg == "--max-episode-steps") {
      number("--max-episode-steps", max_steps, 1);
    } else if (arg == "--no-tf") {
      write_tf = false;
    } else if (arg == "--help" || arg == "-h") {
      usage(argv[0]);
      return 0;
    } else {
      std::fprintf(stderr, "collect: unknown argument '%s'\n", arg.c_str());
      usage(argv[0]);
      return 2;
    }
  }
  if (task.empty() || output.empty()) {
    usage(argv[0]);
    return 2;
  }

  auto loaded = sim::Environment::load(sim::builtin_task_path(task));
  if (!loaded.ok()) {
    std::fprintf(stderr, "collect: %s\n", loaded.error.c_str());
    return 1;
  }
  sim::Environment& env = *loaded.env;
  if (max_steps > 0)
    env.set_max_episode_steps(static_cast<int>(max_steps));
  std::string error;
  auto behaviour = sim::make_behaviour(behaviour_name, env, error);
  if (!behaviour) {
    std::fprintf(stderr, "collect: %s\n", error.c_str());
    return 1;
  }

  rosbag::Bag bag;
  try {
    bag.open(output, rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "collect: cannot write bag '%s': %s\n", output.c_str(), e.what());
    return 1;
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

  sim::EvaluationSummary summary;
  try {
    for (long long e = 0; e < episodes; ++e) {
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
        if (write_tf) {
          ros_sim::update_body_transforms(env_now, t, tf_msg.transforms);
          bag.write("/tf", t, tf_msg);
        }
      };
      auto episode = sim::run_episode(env, recorder, static_cast<std::uint64_t>(seed + e), on_step);
      const ros::Time end = episode_start + period * env.episode_step();
      bag.write(
          "/adr/episode_result", end,
          ros_sim::make_episode_result(env, static_cast<std::uint32_t>(e), episode.behaviour, end));
      summary.episodes.push_back(episode);
      episode_start = end + period;
    }
    bag.close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "collect: writing '%s' failed: %s\n", output.c_str(), e.what());
    return 1;
  }
  sim::summarize(summary);
  std::cout << sim::format_summary(summary, env.task_name(), behaviour_name);
  std::cout << "wrote " << output << "\n";
  return 0;
}
