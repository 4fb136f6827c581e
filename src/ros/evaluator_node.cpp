#include "adr_imitation/ros/evaluator_node.h"

#include <signal.h>
#include <unistd.h>

#include <fstream>
#include <iterator>

#include "adr_imitation/eval/experiment.h"
#include "adr_imitation/ros/parameter_reader.h"

namespace adr_imitation::ros_eval {

namespace {

sim::TerminationReason parse_reason(const std::string& name) {
  for (sim::TerminationReason reason :
       {sim::TerminationReason::kTruncated, sim::TerminationReason::kUnhealthy,
        sim::TerminationReason::kNonFinite, sim::TerminationReason::kMujocoWarning}) {
    if (name == sim::termination_reason_name(reason))
      return reason;
  }
  return sim::TerminationReason::kNone;
}

sim::EpisodeSummary to_summary(const adr_imitation::EpisodeResult& result) {
  sim::EpisodeSummary episode;
  episode.seed = result.seed;
  episode.episode_return = result.episode_return;
  episode.normalized_score = result.normalized_score;
  episode.length = static_cast<int>(result.length);
  episode.reason = parse_reason(result.termination_reason);
  episode.rejected_actions = static_cast<int>(result.rejected_actions);
  episode.behaviour = result.behaviour;
  return episode;
}

// True when the process `pid` runs roslaunch (an argument whose last path element is
// "roslaunch": /usr/bin/roslaunch, or python3 /usr/bin/roslaunch).
bool is_roslaunch(pid_t pid) {
  std::ifstream file("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  const std::string cmdline((std::istreambuf_iterator<char>(file)),
                            std::istreambuf_iterator<char>());
  std::size_t start = 0;
  for (int argument = 0; argument < 2 && start < cmdline.size(); ++argument) {
    const std::size_t end = std::min(cmdline.find('\0', start), cmdline.size());
    const std::string word = cmdline.substr(start, end - start);
    const std::size_t slash = word.rfind('/');
    if (word.substr(slash == std::string::npos ? 0 : slash + 1) == "roslaunch")
      return true;
    start = end + 1;
  }
  return false;
}

}  // namespace

EvaluatorNode::EvaluatorNode(ros::NodeHandle node, ros::NodeHandle private_node) {
  // results on a queue of its own, served by run() (in a node and in a nodelet manager alike)
  node.setCallbackQueue(&callback_queue_);
  // parameters: each problem names its parameter; an unknown name is reported with the nearest
  // known one
  ros_params::ParameterReader p(private_node);
  // first: a nodelet with ~end_launch ends the launch when a later parameter is refused
  p.get("end_launch", &end_launch_);
  p.get("episodes", &episodes_);
  p.require_at_least("episodes", episodes_, 1);
  p.get("output", &output_);
  p.get("label", &label_);
  p.get("timeout", &timeout_);
  p.require_at_least("timeout", timeout_, 0.0, true, " s");
  // set by launch/include/runtime_node.launch for every runtime node; the evaluator has no
  // inline path (its results are handled on its own queue either way)
  bool inline_callbacks = false;
  p.get("inline_callbacks", &inline_callbacks);
  if (!p.ok()) {
    error_ = p.error();
    // logged here, not by main() after run(): the node, and logging with it, shuts down once
    // the caller's handles are gone, and this node keeps none without a subscription (the
    // nodelet runs run() too)
    ROS_FATAL("adr evaluator: %s", error_.c_str());
    return;
  }
  for (const auto& line : p.unknown_reports())
    ROS_WARN("adr evaluator: %s", line.c_str());
  subscriber_ = node.subscribe("adr/episode_result", 100, &EvaluatorNode::on_result, this,
                               ros::TransportHints().tcpNoDelay());
}

void EvaluatorNode::on_result(const adr_imitation::EpisodeResult& result) {
  if (static_cast<int>(summary_.episodes.size()) >= episodes_)
    return;
  summary_.episodes.push_back(to_summary(result));
  task_ = result.task;
  last_result_ = ros::WallTime::now();
  ROS_INFO("adr evaluator: episode %zu/%d  seed %lu  return %.2f  score %.1f  (%s)",
           summary_.episodes.size(), episodes_, static_cast<unsigned long>(result.seed),
           result.episode_return, result.normalized_score, result.termination_reason.c_str());
}

bool EvaluatorNode::run() {
  if (!ok())
    return false;  // a refused parameter, logged by the constructor
  last_result_ = ros::WallTime::now();
  while (ros::ok() && !stop_) {
    callback_queue_.callAvailable(ros::WallDuration(0.01));
    if (static_cast<int>(summary_.episodes.size()) >= episodes_) {
      if (!finish())
        return false;
      if (end_launch_)
        end_parent_launch();
      return true;
    }
    if ((ros::WallTime::now() - last_result_).toSec() > timeout_) {
      ROS_ERROR(
          "adr evaluator: no episode result for %.0f s (%zu of %d collected); is the "
          "simulator running and the policy answering?",
          timeout_, summary_.episodes.size(), episodes_);
      return false;
    }
  }
  return false;
}

// SIGINT to the parent roslaunch, as Ctrl-C would send: roslaunch stops every node and exits
// without the "REQUIRED process has died" banner, which it prints when a required node ends
// before the launch is shutting down. The evaluator stays alive until roslaunch stops it (or
// 30 s) so that its own exit is part of that shutdown.
void EvaluatorNode::end_parent_launch() {
  const pid_t parent = ::getppid();
  if (!is_roslaunch(parent)) {
    ROS_INFO("adr evaluator: ~end_launch: not started by roslaunch; exiting alone");
    return;
  }
  ::kill(parent, SIGINT);
  const ros::WallTime start = ros::WallTime::now();
  while (ros::ok() && !stop_ && (ros::WallTime::now() - start).toSec() < 30.0)
    ros::WallDuration(0.02).sleep();
}

bool EvaluatorNode::finish() {
  sim::summarize(summary_);
  std::printf("%s", sim::format_summary(summary_, task_, label_).c_str());
  std::fflush(stdout);
  if (!output_.empty()) {
    std::string error;
    if (!eval::write_episodes_csv(output_, label_, task_, summary_, error)) {
      ROS_ERROR("adr evaluator: %s", error.c_str());
      return false;
    }
    ROS_INFO("adr evaluator: wrote %s", output_.c_str());
  }
  return true;
}

}  // namespace adr_imitation::ros_eval
