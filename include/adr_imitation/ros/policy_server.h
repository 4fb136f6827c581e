// The policy server node: ROS plumbing around serve::ServingCore. Observations in (an
// ObservationInput, tcpNoDelay), actions out (the command as the type of the model's data spec,
// a CommandOutput: Twist, JointTrajectory, ..., std_msgs/Float64MultiArray without one; and
// adr_imitation/Action carrying the answered stamp), the ~load_policy service and the trainer's
// new-model topic for hot reload, dynamic_reconfigure of the limits, an OOD score topic and
// /diagnostics.
//
// Threads: the control thread (the node's global callback queue, spun by spin()) runs the
// observation callbacks, the fixed-rate, watchdog and clock timers and diagnostics, each under
// the control mutex. With ~inline_callbacks an observation is handled in the thread that
// delivers it whenever the control path is free (in a nodelet manager: inside the publisher's
// publish() call; from another process: roscpp's network thread), and queued for the control
// thread otherwise (ros_common::InlineCallbackQueue). The action
// is computed on it with no thread team (Eigen's products are limited to the calling thread).
// The OOD score is computed by a worker thread at nice 19 (serve::OodWorker), handed the newest
// step without blocking; only with ~ood_safe_action, whose verdict decides the action, is it
// computed on the control thread before the action. A loader thread (its own callback queue)
// runs ~load_policy, the new-model topic and dynamic_reconfigure; it loads and validates models
// (or rebuilds the running one with new limits) and hands them to the control path through a
// lock-free slot, so control never waits for a load or a reconfiguration.
//
// Real time (~realtime_priority > 0): the act path runs SCHED_FIFO at that priority, the
// process's memory locked (mlockall). The observation callbacks and the fixed-rate, watchdog
// and clock timers then go to a control queue of their own, served by a control thread
// ("adr_act") at that priority; roscpp's network thread ("ros_poll"), which reads the
// observations of other processes and writes the actions to them, switches itself at its next
// poll; a thread that delivers an observation inline (~inline_callbacks: the publisher's, in
// a nodelet manager) switches itself when it first runs the act. Diagnostics and the input
// and action-rate checks stay on the node's queue at normal priority, like the loader
// ("adr_loader") and the OOD worker (nice 19); the control mutex inherits priority, so a
// normal-priority holder runs at the act path's priority while the act path waits for it.
// Without the permission the node says so by name at start-up, and stops
// (~realtime_required, the default) or runs at normal priority.
//
// Time: ROS time moving backwards (a simulator restart, a second `rosbag play --clock`), or
// forwards by more than ~time_jump_forward_threshold, clears the stored messages and the
// fixed-rate observation; the next complete observation is served by the policy again.
//
// Input: a serve::InputMonitor turns /diagnostics WARN, and logs each change once, when no
// observation arrives within ~observation_grace_period of the server having a policy, or when
// they arrive outside the ~expected_observation_rate band.
// Output: a serve::RateBand does the same for the published actions (policy and safe actions)
// against the ~expected_action_rate band, once the server has a policy and has published a
// first action.
// dynamic_reconfigure: a change is checked by the start-up rules (check_live_limits()); a bad
// one is refused as a whole, with the start-up message, and the values in force stay.
// Parameters: config/policy_server_template.yaml.
#pragma once

#include <adr_imitation/Action.h>
#include <adr_imitation/LoadPolicy.h>
#include <adr_imitation/OodScore.h>
#include <adr_imitation/PolicyServerConfig.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <boost/signals2/connection.hpp>

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "adr_imitation/ros/command_output.h"
#include "adr_imitation/ros/inline_callback_queue.h"
#include "adr_imitation/ros/message_pool.h"
#include "adr_imitation/ros/policy_server_input.h"
#include "adr_imitation/ros/policy_server_params.h"
#include "adr_imitation/serve/input_monitor.h"
#include "adr_imitation/serve/ood_worker.h"
#include "adr_imitation/serve/rate_band.h"
#include "adr_imitation/serve/serving_core.h"
#include "adr_imitation/serve/statistics.h"
#include "adr_imitation/serve/time_jump.h"

namespace adr_imitation::ros_serve {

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

  /// Spins the node's queue until shutdown (the loader thread, and with ~realtime_priority
  /// the control thread, spin by themselves).
  void spin();

 private:
  bool make_input();
  // ~realtime_priority: checks the permission, locks the memory; false (error_ set) when
  // missing and ~realtime_required
  bool prepare_realtime();
  // ~realtime_priority: the control thread and roscpp's network thread at that priority
  void start_realtime_threads();
  // the calling thread at ~realtime_priority, once per thread (inline delivery, the network
  // thread)
  void ensure_realtime_thread(const char* role);
  void start_reconfigure_server();
  void on_sample(const ObservationSample& sample);
  void on_rate_tick(const ros::SteadyTimerEvent&);
  void on_watchdog(const ros::SteadyTimerEvent&);
  // the input monitor's and the action band's periodic check: logs each change of either once
  void on_input_check(const ros::SteadyTimerEvent&);
  // at_observation false: a timer's check, which detects backward jumps only
  void check_clock(const ros::Time& now, bool at_observation = true);
  void after_publish(const serve::StepResult& result, const ros::Time& stamp);
  // advertises `command` and hands it to the control path (once: the command is then fixed)
  void adopt_command(std::unique_ptr<CommandOutput> command);
  // "geometry_msgs/Twist [linear.x, angular.z] on /cmd_vel", or the topic before a model
  std::string describe_command() const;
  void publish(const serve::StepResult& result, const ros::Time& stamp);
  void report(const serve::StepResult& result, const ros::Time& stamp,
              const ObservationSample* sample);
  // publishes a score and warns (throttled); callable from the control thread (inline scores,
  // `safe_action`: the score decided the action) or the OOD thread, each with its own message
  // and throttle
  void report_ood(const serve::OodWorker::Score& score, bool safe_action,
                  adr_imitation::OodScore& msg, ros::WallTime& last_warning, std::uint64_t flagged);
  bool on_load_policy(adr_imitation::LoadPolicy::Request& request,
                      adr_imitation::LoadPolicy::Response& response);
  void on_model_update(const std_msgs::String::ConstPtr& msg);
  // a change of the live limits (policy_server_reconfigure.cpp): checked by the start-up rules;
  // refused as a whole (`config` reset to the values in force) or applied between two
  // observations
  void on_reconfigure(adr_imitation::PolicyServerConfig& config, std::uint32_t level);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);
  // the action band's state in words ("published actions at 12.0 Hz, below the expected ...")
  std::string describe_action_rate() const;

  ros::NodeHandle node_, private_node_;
  std::string error_;
  std::vector<std::string> unknown_params_;  // before params_: filled by its initialiser
  PolicyServerParams params_;
  ros::WallTime start_time_;            // announcements of older files do not replace ~model_path
  std::recursive_mutex control_mutex_;  // held by every control-path callback
  // ~realtime_priority: the act path's callbacks and timers, spun by control_thread_ (declared
  // before the subscriptions and timers that use it)
  ros::CallbackQueue control_queue_;
  std::thread control_thread_;
  std::atomic<bool> control_running_{false};
  bool realtime_ = false;       // the act path runs SCHED_FIFO at params_.realtime_priority
  std::string realtime_state_;  // for diagnostics: "SCHED_FIFO 50, memory locked", "off", why
  boost::signals2::connection poll_listener_;  // roscpp's network thread switching itself
  std::atomic<bool> poll_thread_switched_{false};
  std::unique_ptr<ros_common::InlineCallbackQueue> inline_queue_;  // ~inline_callbacks
  std::unique_ptr<ObservationInput> input_;  // after the queue its subscriptions use
  serve::ServingCore core_;

  // loader side
  ros::CallbackQueue loader_queue_;
  ros::WallTimer loader_name_timer_;  // names the loader thread once (after its queue: goes first)
  std::unique_ptr<ros::AsyncSpinner> loader_spinner_;
  ros::ServiceServer load_service_;
  ros::Subscriber model_update_sub_;
  ros::Publisher active_model_pub_;
  std::mutex load_mutex_;  // serialises loads and reconfigurations; guards the fields below
  int accepted_observation_dim_ = 0, accepted_action_dim_ = 0;
  serve::SafetyConfig live_safety_;  // the settings of the newest load or reconfiguration
  std::shared_ptr<const core::Model> active_model_;  // rebuilt with new settings on reconfigure
  std::string active_path_;
  std::uint32_t active_checksum_ = 0;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<adr_imitation::PolicyServerConfig>> reconfigure_;
  adr_imitation::PolicyServerConfig reconfigure_state_;
  std::mutex info_mutex_;  // held briefly; guards the fields below (read by diagnostics)
  std::string active_summary_, last_load_message_, last_reconfigure_message_;
  std::string last_refused_reconfiguration_;  // why, as the start-up check words it
  std::uint64_t loads_ok_ = 0, loads_failed_ = 0, reconfigurations_ = 0;
  std::uint64_t reconfigurations_refused_ = 0;
  std::uint64_t ignored_announcements_ = 0;

  // control side: every callback under control_mutex_ (one at a time)
  ros::Publisher action_pub_, ood_pub_;
  // the command: created by the constructor (~data_spec_file) or the first load, then fixed;
  // the control path reads command_ (null: none)
  std::unique_ptr<CommandOutput> command_output_;
  std::atomic<CommandOutput*> command_{nullptr};
  ros::SteadyTimer rate_timer_, watchdog_timer_, diagnostic_timer_, clock_timer_;
  serve::TimeJumpDetector time_jumps_;
  std::uint64_t timeline_restarts_ = 0;  // a source's stamps went back (no clock jump)
  ros_common::MessagePool<adr_imitation::Action> action_pool_;
  adr_imitation::OodScore ood_msg_, background_ood_msg_;
  ros::WallTime last_background_ood_warning_;
  std::unique_ptr<serve::OodWorker> ood_worker_;  // scores the actions at the lowest priority
  ros::Time newest_stamp_;
  serve::LatencyStatistics latency_;
  serve::RateMeter observation_rate_;
  serve::InputMonitor input_monitor_;  // a dead or slow input; started once a policy serves
  serve::RateBand action_rate_;        // the published actions; judged once a policy serves
  ros::SteadyTimer input_timer_;
  double observation_rate_value_ = 0.0;
  diagnostic_updater::Updater updater_;
  ros::WallTime last_warning_[static_cast<int>(serve::GuardEvent::kCount)];
  ros::WallTime last_ood_warning_;
};

}  // namespace adr_imitation::ros_serve
