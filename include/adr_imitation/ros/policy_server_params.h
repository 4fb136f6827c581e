// The policy server's parameters: what they are, their defaults, and their validation (types,
// ranges, unknown names). config/policy_server_template.yaml is the manual.
#pragma once

#include <ros/node_handle.h>

#include <string>
#include <vector>

#include "adr_imitation/serve/input_monitor.h"
#include "adr_imitation/serve/safety.h"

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
  double source_wait = 0.1;    ///< data spec: wait for sources stamped like the trigger (s)
  std::string observation_topic = "adr/observation";
  std::string action_topic = "adr/action";
  std::string command_topic = "adr/command";
  bool publish_action = true;
  bool publish_command = true;
  /// The trainer's announcements (relative to the node's namespace); "" disables.
  std::string model_updates_topic = "adr_trainer/model_updates";
  /// Hot-load announced models. With a start-up model, announcements of files written before
  /// the server started are ignored either way (the start-up model wins).
  bool follow_model_updates = true;
  int queue_size = 10;
  /// Handle an observation in the thread that delivers it when the control path is free
  /// (a function call inside the publisher's publish() in a nodelet manager), else queue it.
  bool inline_callbacks = false;
  /// SCHED_FIFO priority (1-99) of the act path's threads (observation delivery, act,
  /// publish), with the process's memory locked; 0 = normal priority.
  int realtime_priority = 0;
  /// Without the permission ~realtime_priority needs (CAP_SYS_NICE or rtprio, CAP_IPC_LOCK or
  /// memlock): refuse to start (true), or run without it and say so (false).
  bool realtime_required = true;
  bool publish_ood = true;
  double diagnostic_period = 1.0;  ///< seconds (wall)
  /// ROS time moving forward by more than this between two checks (20 Hz, and every
  /// observation) counts as a jump, like a backward step always does; 0 disables.
  double time_jump_forward_threshold = 10.0;
  /// What the observations should look like: /diagnostics turns WARN, and the log says so once,
  /// when none arrives within ~observation_grace_period of the server having a model, or when
  /// they arrive outside the ~expected_observation_rate band (~observation_rate_tolerance).
  serve::InputExpectation input;
  /// What the published actions should look like: /diagnostics turns WARN, and the log says so
  /// once (and once when the rate is back), when actions are published at a rate outside
  /// ~expected_action_rate * (1 -/+ ~action_rate_tolerance); 0 = no band.
  double expected_action_rate = 0.0;
  double action_rate_tolerance = 0.25;
  serve::SafetyConfig safety;
};

/// What read_params() found.
struct ParamsReport {
  std::string error;  ///< empty when usable; otherwise names the parameter
  /// One line per private parameter the server does not know ("unknown parameter ~x (did you
  /// mean ~y?)").
  std::vector<std::string> unknown;
};

/// Reads and validates the parameters of `private_node` into `params`.
ParamsReport read_params(const ros::NodeHandle& private_node, PolicyServerParams* params);

/// The rules of the live-tunable limits (stale_timeout, max_action_change, ood_threshold): one
/// copy, for the start-up parameters (read_params()) and for dynamic_reconfigure. "" when
/// `safety` may serve; else the first rule broken, worded as at start-up: "~stale_timeout must
/// be >= 0 s (0 = no watchdog), got -1", "~max_action_change must be >= 0 (0 = off), got nan",
/// "~ood_threshold must be finite (or ~ood_threshold_calibrated true), got inf". With
/// `ood_threshold_calibrated` a NaN ood_threshold (the calibrated one) is fine.
std::string check_live_limits(const serve::SafetyConfig& safety, bool ood_threshold_calibrated);

/// The live-tunable limits in force, for diagnostics and the log: "max_action_change 0,
/// stale_timeout 0.5 s, clamp on, ood_threshold calibrated, ood_safe_action off".
std::string describe_limits(const serve::SafetyConfig& safety);

}  // namespace adr_imitation::ros_serve
