// The policy server node: ROS plumbing around serve::ServingCore. Observations in (an
// ObservationInput, tcpNoDelay), actions out (std_msgs/Float64MultiArray and
// adr_imitation/Action carrying the answered stamp), the ~load_policy service and the trainer's
// new-model topic for hot reload, an OOD score topic and /diagnostics.
//
// Threads: the control thread (the node's global callback queue, spun by spin()) runs the
// observation callbacks, the fixed-rate and watchdog timers and diagnostics; a loader thread
// (its own callback queue) runs ~load_policy and the new-model topic, loads and validates
// models and hands them to the control path through a lock-free slot, so control never waits
// for a load. Parameters: config/policy_server_template.yaml.
#pragma once

#include <adr_imitation/Action.h>
#include <adr_imitation/LoadPolicy.h>
#include <adr_imitation/OodScore.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>

#include <memory>
#include <mutex>
#include <string>

#include "adr_imitation/ros/policy_server_input.h"
#include "adr_imitation/serve/serving_core.h"
#include "adr_imitation/serve/statistics.h"

namespace adr_imitation::ros_serve {

/// Act on every new observation, or at a fixed rate on the newest one.
enum class ServeMode { kEveryObservation, kFixedRate };

/// The node's parameters (read from its private namespace by read_params()).
struct PolicyServerParams {
  std::string model_path;  ///< loaded at start-up when not empty
  ServeMode mode = ServeMode::kEveryObservation;
  double rate = 100.0;          ///< Hz, kFixedRate
  double watchdog_rate = 50.0;  ///< Hz, stale checks between observations (kEveryObservation)
  /// "auto": the data spec of ~model_path's model (or ~data_spec_file) when it has one, else
  /// Observation messages on observation_topic; "observation_message"; "data_spec".
  std::string observation_input = "auto";
  std::string data_spec_file;  ///< YAML data spec for "data_spec" without a start-up model
  std::string trigger_topic;   ///< data spec: the source whose messages trigger (first)
  std::string observation_topic = "adr/observation";
  std::string action_topic = "adr/action";
  std::string command_topic = "adr/command";
  bool publish_action = true;
  bool publish_command = true;
  std::string model_updates_topic = "/adr_trainer/model_updates";  ///< "" disables
  int queue_size = 10;
  bool publish_ood = true;
  double diagnostic_period = 1.0;  ///< seconds (wall)
  serve::SafetyConfig safety;
};

/// Reads the parameters; returns an empty string or what is wrong (names the parameter).
std::string read_params(const ros::NodeHandle& private_node, PolicyServerParams* params);

class PolicyServerNode {
 public:
  /// Reads parameters, subscribes, advertises and loads ~model_path. Check ok() afterwards.
  /// `input` null means the one ~observation_input selects.
  PolicyServerNode(ros::NodeHandle node, ros::NodeHandle private_node,
                   std::unique_ptr<ObservationInput> input = nullptr);
  ~PolicyServerNode();

  /// False when the parameters are unusable or the start-up model failed to load.
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  /// Loads, validates and hands over a model (the loader thread's work; callable from any
  /// thread but the control thread). On failure the running policy keeps serving; `message`
  /// says why, or what was loaded.
  bool load(const std::string& path, std::string* message);

  /// Spins the control thread until shutdown (the loader thread spins by itself).
  void spin();

 private:
  void on_sample(const ObservationSample& sample);
  void on_rate_tick(const ros::SteadyTimerEvent&);
  void on_watchdog(const ros::SteadyTimerEvent&);
  void publish(const serve::StepResult& result, const ros::Time& stamp);
  void report(const serve::StepResult& result, const ros::Time& stamp, std::size_t size);
  bool on_load_policy(adr_imitation::LoadPolicy::Request& request,
                      adr_imitation::LoadPolicy::Response& response);
  void on_model_update(const std_msgs::String::ConstPtr& msg);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  ros::NodeHandle node_, private_node_;
  std::string error_;
  PolicyServerParams params_;
  std::unique_ptr<ObservationInput> input_;
  serve::ServingCore core_;

  // loader side
  ros::CallbackQueue loader_queue_;
  std::unique_ptr<ros::AsyncSpinner> loader_spinner_;
  ros::ServiceServer load_service_;
  ros::Subscriber model_update_sub_;
  ros::Publisher active_model_pub_;
  std::mutex load_mutex_;  // serialises loads
  int accepted_observation_dim_ = 0, accepted_action_dim_ = 0;
  std::mutex info_mutex_;  // held briefly; guards the fields below (read by diagnostics)
  std::string active_summary_, last_load_message_;
  std::uint64_t loads_ok_ = 0, loads_failed_ = 0;

  // control side
  ros::Publisher action_pub_, command_pub_, ood_pub_;
  ros::SteadyTimer rate_timer_, watchdog_timer_, diagnostic_timer_;
  adr_imitation::Action action_msg_;
  std_msgs::Float64MultiArray command_msg_;
  adr_imitation::OodScore ood_msg_;
  ros::Time newest_stamp_;
  serve::LatencyStatistics latency_;
  serve::RateMeter observation_rate_;
  double observation_rate_value_ = 0.0;
  diagnostic_updater::Updater updater_;
  ros::WallTime last_warning_[static_cast<int>(serve::GuardEvent::kCount)];
  ros::WallTime last_ood_warning_;
};

}  // namespace adr_imitation::ros_serve
