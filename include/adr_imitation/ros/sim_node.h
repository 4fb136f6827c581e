// SimNode: the ROS adapter of the MuJoCo simulator. Owns the publishers, subscribers and
// services and one sim::Environment; all simulation logic lives in the sim core.
//
// Parameters (private, see config/sim_node.yaml for the commented template):
//   ~task                 built-in task name or path to a task YAML (default "pendulum")
//   ~mode                 "lockstep" (default) or "realtime"
//   ~lockstep_timeout     wall seconds to wait for the answer to an observation before warning
//                         and publishing it again (default 1.0)
//   ~real_time_factor     realtime mode: simulated seconds per wall second (default 1.0)
//   ~auto_reset           start the next episode when one ends (default true); otherwise pause
//   ~seed                 seed of the first episode; episode i uses seed + i (default 0)
//   ~max_episode_steps    override of the task's truncation length (default 0 = task's)
//   ~max_episodes         stop run() after this many finished episodes (default 0 = never)
//   ~max_control_steps    stop run() after this many control steps (default 0 = never)
//   ~start_paused         (default false)
//   ~wait_for_result_subscribers  the first episode starts only once adr/episode_result has
//                         this many subscribers, so that a listener started with the
//                         simulator (the evaluator, a recorder) misses no episode (default 0)
//   ~tf_every             publish tf every N control steps (default 1; 0 = never)
//   ~markers_every        publish the geom markers every N control steps (default 10; 0 = never)
//   ~behaviour_label      EpisodeResult.behaviour (default "policy")
//   ~inline_callbacks     handle an action in the thread that delivers it when the simulator
//                         is free to take it (default false; launch files set it with
//                         use_nodelets): in a nodelet manager the policy's answer then arrives
//                         as a function call inside the observation's publication
//   ~realtime_priority    realtime mode: the loop thread runs SCHED_FIFO at this priority
//                         (1-99), the process's memory locked, so that it steps on time under
//                         CPU load (default 0 = normal priority; ignored, with a warning, in
//                         lockstep); subscriptions and services stay at normal priority
//   ~realtime_required    without the permission for ~realtime_priority (CAP_SYS_NICE or an
//                         rtprio limit): refuse to start (default true), or run at normal
//                         priority and say so
//   /use_sim_time         when true, /clock is published (simulated time, monotonic across
//                         resets) and every stamp is simulated time; otherwise stamps are wall
//                         time
// Checked like the policy server's (ros_params::ParameterReader): a value of the wrong type or
// out of range stops the node (error() names the parameter: "~lockstep_timeout must be a
// number, got a string ('fast')"); an unknown private parameter is logged (WARN) with the
// nearest known name ("unknown parameter ~lockstep_timout (did you mean ~lockstep_timeout?)").
// Topics (relative names; remap as needed):
//   out adr/observation (adr_imitation/Observation), joint_states (sensor_msgs/JointState),
//       adr/episode_result (adr_imitation/EpisodeResult), adr/sim/markers
//       (visualization_msgs/MarkerArray), adr/sim/real_time_factor (std_msgs/Float64, realtime),
//       /tf, /clock
//   in  adr/action (adr_imitation/Action; in lockstep only the one whose observation_stamp
//       matches the last observation counts), adr/command (std_msgs/Float64MultiArray; in
//       lockstep the first one after an observation counts). Both with tcpNoDelay.
//   A task with a `robot:` block (tasks/mobile_base) also publishes its standard topics under
//   their names made relative to the node's namespace (odom: nav_msgs/Odometry, scan:
//   sensor_msgs/LaserScan, imu: sensor_msgs/Imu), its robot frames on /tf (instead of the
//   world -> body frames) and /tf_static, and takes its command (cmd_vel: geometry_msgs/Twist)
//   like adr/command.
// Services: ~reset (adr_imitation/Reset), ~pause, ~unpause (std_srvs/Trigger),
//           ~step (adr_imitation/Step: while paused, step N times with the held action).
// A NaN/Inf action or one of the wrong length is rejected by the environment (previous action
// held), warned about (throttled) and counted in EpisodeResult.rejected_actions.
#pragma once

#include <adr_imitation/Action.h>
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <adr_imitation/Reset.h>
#include <adr_imitation/Step.h>
#include <geometry_msgs/Twist.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "adr_imitation/ros/inline_callback_queue.h"
#include "adr_imitation/ros/message_pool.h"
#include "adr_imitation/ros/robot_topics.h"
#include "adr_imitation/sim/environment.h"

namespace adr_imitation::ros_sim {

class SimNode {
 public:
  // Reads parameters and loads the task. Check ok() / error() before run().
  SimNode(ros::NodeHandle node, ros::NodeHandle private_node);
  ~SimNode();

  bool ok() const { return env_ != nullptr; }
  const std::string& error() const { return error_; }

  // Runs the simulation loop until ros::ok() is false, stop() or a max_* limit is reached.
  // Services and subscriptions are on a callback queue of the node's own, served by two
  // spinner threads while it runs (in a node and in a nodelet manager alike); the loop itself
  // runs on the calling thread (main() in the node, a thread of the nodelet's).
  void run();
  // Asks run() to return (thread-safe).
  void stop();

  // Control steps run so far (thread-safe), e.g. for benchmarks.
  long control_steps() const;

 private:
  enum class Mode { kLockstep, kRealtime };

  void run_lockstep(std::unique_lock<std::recursive_mutex>& lock);
  void run_realtime(std::unique_lock<std::recursive_mutex>& lock);
  // ~realtime_priority: checks the permission and locks the memory; false (error_ set) when
  // missing and ~realtime_required
  bool prepare_realtime();
  // steps with `action`, publishes, handles the episode end; lock held
  void step_locked(const Eigen::VectorXd& action);
  void start_episode_locked(std::uint64_t seed);
  void finish_episode_locked(const std::string& reason);
  void publish_new_observation_locked(bool force_state);
  void publish_state_locked(bool force);
  bool limits_reached_locked() const;
  // waits, the lock released meanwhile, for ~wait_for_result_subscribers subscribers of the
  // episode results; false when stopped first
  bool wait_for_result_subscribers_locked(std::unique_lock<std::recursive_mutex>& lock);
  ros::Time stamp_locked() const;

  void on_action(const adr_imitation::Action::ConstPtr& msg);
  void on_command(const std_msgs::Float64MultiArray::ConstPtr& msg);
  // a robot task's Twist command (its `robot.command`), as a command of those values
  void on_twist(const geometry_msgs::Twist::ConstPtr& msg);
  // an unstamped command's values as the answer (lockstep: the first after an observation)
  void take_command_locked(const Eigen::VectorXd& values);
  bool on_reset(adr_imitation::Reset::Request& request, adr_imitation::Reset::Response& response);
  bool on_pause(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);
  bool on_unpause(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);
  bool on_step(adr_imitation::Step::Request& request, adr_imitation::Step::Response& response);

  // declared before the handles and subscriptions using them
  ros::CallbackQueue callback_queue_;
  // state, guarded by mutex_ (recursive: an action handled inline arrives in the thread that
  // holds it to publish the observation); every callback of the node takes it
  mutable std::recursive_mutex mutex_;
  ros_common::InlineCallbackQueue inline_queue_{mutex_, &callback_queue_};
  ros::NodeHandle node_, private_node_;
  std::unique_ptr<sim::Environment> env_;
  std::string error_;

  // parameters
  Mode mode_ = Mode::kLockstep;
  double lockstep_timeout_ = 1.0, real_time_factor_ = 1.0;
  bool auto_reset_ = true, use_sim_time_ = false;
  std::uint64_t first_seed_ = 0;
  long max_episodes_ = 0, max_control_steps_ = 0;
  int tf_every_ = 1, markers_every_ = 10;
  int wait_for_result_subscribers_ = 0;
  std::string behaviour_label_ = "policy";
  std::string robot_command_topic_;  // a robot task's command topic, relative

  bool inline_callbacks_ = false;
  int realtime_priority_ = 0;  // realtime mode: the loop thread's SCHED_FIFO priority
  bool realtime_required_ = true;
  bool realtime_ = false;  // permitted: run_realtime() switches its thread

  // state, guarded by mutex_
  std::condition_variable_any wake_;
  bool stop_ = false, paused_ = false;
  bool waiting_reset_ = false;        // episode ended without auto reset
  bool answer_ready_ = false;         // answer_ holds an action to step with
  bool awaiting_answer_ = false;      // lockstep: the last observation is not answered yet
  bool stamped_answers_ = false;      // an adr_imitation/Action has arrived: commands are ignored
  std::uint64_t commands_taken_ = 0;  // unstamped commands used as answers
  Eigen::VectorXd answer_, held_action_;
  ros::Time sim_time_, last_observation_stamp_;
  long control_steps_ = 0, episodes_done_ = 0, rejected_total_ = 0, episode_index_ = 0;
  long timeouts_ = 0;
  int service_steps_ = 0;
  ros::WallTime last_reject_warning_, last_timeout_warning_;

  // messages (preallocated)
  ros_common::MessagePool<adr_imitation::Observation> observation_pool_;
  boost::shared_ptr<adr_imitation::Observation> observation_ =
      boost::make_shared<adr_imitation::Observation>();  // the current one
  ros_common::MessagePool<rosgraph_msgs::Clock> clock_pool_;
  sensor_msgs::JointState joint_msg_;
  std::vector<geometry_msgs::TransformStamped> transforms_;
  visualization_msgs::MarkerArray markers_;

  ros::Publisher observation_pub_, joint_pub_, result_pub_, marker_pub_, clock_pub_, rtf_pub_;
  ros::Subscriber action_sub_, command_sub_;
  // a task that publishes like a real robot (robot: block): its standard topics and command
  std::unique_ptr<RobotTopics> robot_;
  ros::Publisher odometry_pub_, imu_pub_, scan_pub_;
  ros::Subscriber robot_command_sub_;  // its Twist or group command
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> static_broadcaster_;
  bool static_sent_ = false;
  Eigen::VectorXd twist_action_;
  ros::ServiceServer reset_srv_, pause_srv_, unpause_srv_, step_srv_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;
};

}  // namespace adr_imitation::ros_sim
