#include "adr_imitation/ros/sim_node.h"

#include <rosgraph_msgs/Clock.h>
#include <std_msgs/Float64.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "adr_imitation/ros/parameter_reader.h"
#include "adr_imitation/ros/sim_ros.h"
#include "adr_imitation/ros/throttle.h"
#include "adr_imitation/serve/realtime.h"
#include "adr_imitation/sim/builtin_tasks.h"

namespace adr_imitation::ros_sim {

using ros_common::throttle;

SimNode::SimNode(ros::NodeHandle node, ros::NodeHandle private_node)
    : node_(node), private_node_(private_node) {
  // the subscriptions and services on a queue of their own, spun by run()'s spinner: the same
  // threads in a node and in a nodelet manager (whose own queues stay untouched)
  node_.setCallbackQueue(&callback_queue_);
  private_node_.setCallbackQueue(&callback_queue_);
  // parameters: each problem names its parameter; an unknown name is reported with the nearest
  // known one
  std::string task = "pendulum", mode = "lockstep";
  int seed = 0, max_episode_steps = 0, max_episodes = 0, max_control_steps = 0;
  bool start_paused = false;
  ros_params::ParameterReader p(private_node_);
  p.get("task", &task);
  p.get("mode", &mode);
  if (mode == "lockstep") {
    mode_ = Mode::kLockstep;
  } else if (mode == "realtime") {
    mode_ = Mode::kRealtime;
  } else {
    p.fail("~mode must be 'lockstep' or 'realtime', got '" + mode + "'");
  }
  p.get("lockstep_timeout", &lockstep_timeout_);
  p.require_at_least("lockstep_timeout", lockstep_timeout_, 0.0, true, " s");
  p.get("real_time_factor", &real_time_factor_);
  p.require_at_least("real_time_factor", real_time_factor_, 0.0, true);
  p.get("auto_reset", &auto_reset_);
  p.get("seed", &seed);
  p.require_at_least("seed", seed, 0);
  p.get("max_episode_steps", &max_episode_steps);
  p.require_at_least("max_episode_steps", max_episode_steps, 0, " (0 = the task's)");
  p.get("max_episodes", &max_episodes);
  p.require_at_least("max_episodes", max_episodes, 0, " (0 = no limit)");
  p.get("max_control_steps", &max_control_steps);
  p.require_at_least("max_control_steps", max_control_steps, 0, " (0 = no limit)");
  p.get("tf_every", &tf_every_);
  p.require_at_least("tf_every", tf_every_, 0, " (0 = never)");
  p.get("markers_every", &markers_every_);
  p.require_at_least("markers_every", markers_every_, 0, " (0 = never)");
  p.get("behaviour_label", &behaviour_label_);
  p.get("start_paused", &start_paused);
  p.get("inline_callbacks", &inline_callbacks_);
  p.get("wait_for_result_subscribers", &wait_for_result_subscribers_);
  p.require_at_least("wait_for_result_subscribers", wait_for_result_subscribers_, 0);
  p.get("realtime_priority", &realtime_priority_);
  p.require_at_least("realtime_priority", realtime_priority_, 0, " (0 = off)");
  if (p.ok() && realtime_priority_ > 99) {
    p.fail("~realtime_priority must be <= 99 (a SCHED_FIFO priority, 0 = off), got " +
           std::to_string(realtime_priority_));
  }
  p.get("realtime_required", &realtime_required_);
  ros::param::param("/use_sim_time", use_sim_time_, false);
  if (!p.ok()) {
    error_ = p.error();
    return;
  }
  for (const auto& line : p.unknown_reports())
    ROS_WARN("adr sim: %s", line.c_str());
  first_seed_ = static_cast<std::uint64_t>(seed);
  max_episodes_ = max_episodes;
  max_control_steps_ = max_control_steps;
  paused_ = start_paused;
  if (!prepare_realtime())
    return;

  auto loaded = sim::Environment::load(sim::builtin_task_path(task));
  if (!loaded.ok()) {
    error_ = "cannot load task '" + task + "': " + loaded.error;
    return;
  }
  env_ = std::move(loaded.env);
  if (max_episode_steps > 0)
    env_->set_max_episode_steps(max_episode_steps);
  held_action_ = Eigen::VectorXd::Zero(env_->action_dim());
  env_->ctrl_to_action(Eigen::VectorXd::Zero(env_->action_dim())
                           .cwiseMax(env_->ctrl_low())
                           .cwiseMin(env_->ctrl_high()),
                       held_action_);
  answer_ = held_action_;
  sim_time_ = sim_time_origin();

  init_joint_state(*env_, joint_msg_);
  init_body_transforms(*env_, transforms_);
  init_geom_markers(*env_, markers_);

  // ROS interfaces
  observation_pub_ = node_.advertise<adr_imitation::Observation>(topics::kObservation, 10);
  joint_pub_ = node_.advertise<sensor_msgs::JointState>(topics::kJointStates, 10);
  result_pub_ = node_.advertise<adr_imitation::EpisodeResult>(topics::kEpisodeResult, 100);
  marker_pub_ = node_.advertise<visualization_msgs::MarkerArray>(topics::kMarkers, 2);
  if (use_sim_time_)
    // latched: a node that starts while the simulator waits for an answer gets the time at once
    // instead of stamping its first answers with 0
    clock_pub_ = node_.advertise<rosgraph_msgs::Clock>("/clock", 10, true);
  if (mode_ == Mode::kRealtime) {
    rtf_pub_ = node_.advertise<std_msgs::Float64>(topics::kRealTimeFactor, 1);
  }
  tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  std::string robot_error;
  robot_ = RobotTopics::create(*env_, &robot_error);
  if (!robot_error.empty()) {
    error_ = "task '" + task + "': " + robot_error;
    env_.reset();
    return;
  }
  if (robot_) {
    // the robot's names relative to the node's namespace, as a driver's would be
    const auto relative = [](const std::string& topic) {
      return topic.substr(std::min(topic.find_first_not_of('/'), topic.size()));
    };
    const sim::RobotInterfaceSpec& robot = robot_->spec();
    if (robot.odometry)
      odometry_pub_ = node_.advertise<nav_msgs::Odometry>(relative(robot.odometry->topic), 10);
    if (robot.imu)
      imu_pub_ = node_.advertise<sensor_msgs::Imu>(relative(robot.imu->topic), 10);
    if (robot.laser_scan)
      scan_pub_ = node_.advertise<sensor_msgs::LaserScan>(relative(robot.laser_scan->topic), 10);
    if (!robot_->static_transforms().transforms.empty())
      static_broadcaster_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
    robot_command_topic_ = robot.command ? relative(robot.command->topic) : std::string();
  }
  const auto hints = ros::TransportHints().tcpNoDelay();
  // inline: an answer from a policy in the same manager is handled inside the observation's
  // publication (the loop thread holds mutex_ there), no spinner thread to wake
  ros::NodeHandle answers(node_);
  if (inline_callbacks_)
    answers.setCallbackQueue(&inline_queue_);
  action_sub_ = answers.subscribe(topics::kAction, 10, &SimNode::on_action, this, hints);
  command_sub_ = answers.subscribe(topics::kCommand, 10, &SimNode::on_command, this, hints);
  if (robot_ && robot_->spec().command && robot_->spec().command->type == "geometry_msgs/Twist")
    robot_command_sub_ =
        answers.subscribe(robot_command_topic_, 10, &SimNode::on_twist, this, hints);
  // a group command on the robot's own topic, taken like adr/command
  if (robot_ && robot_->spec().command &&
      robot_->spec().command->type == "std_msgs/Float64MultiArray" &&
      robot_command_topic_ != topics::kCommand)
    robot_command_sub_ =
        answers.subscribe(robot_command_topic_, 10, &SimNode::on_command, this, hints);
  reset_srv_ = private_node_.advertiseService("reset", &SimNode::on_reset, this);
  pause_srv_ = private_node_.advertiseService("pause", &SimNode::on_pause, this);
  unpause_srv_ = private_node_.advertiseService("unpause", &SimNode::on_unpause, this);
  step_srv_ = private_node_.advertiseService("step", &SimNode::on_step, this);
  ROS_INFO("adr sim: task '%s' (%d observations, %d actions, %.4f s control period), %s mode%s%s",
           env_->task_name().c_str(), env_->observation_dim(), env_->action_dim(),
           env_->control_period(), mode.c_str(), use_sim_time_ ? ", publishing /clock" : "",
           inline_callbacks_ ? ", actions handled inline" : "");
}

SimNode::~SimNode() = default;

bool SimNode::prepare_realtime() {
  if (realtime_priority_ == 0)
    return true;
  if (mode_ != Mode::kRealtime) {
    ROS_WARN(
        "adr sim: ~realtime_priority %d is for ~mode realtime; the lockstep loop runs at normal "
        "priority",
        realtime_priority_);
    return true;
  }
  const serve::RealtimeStatus status = serve::prepare_realtime(realtime_priority_);
  const std::string name = "~realtime_priority " + std::to_string(realtime_priority_);
  if (!status.ok() && realtime_required_) {
    error_ = name + ": " + status.message() +
             "; not starting (~realtime_required true; false runs without it)";
    return false;
  }
  realtime_ = status.scheduling;
  // a callback holding the state's mutex lends it the loop's priority while the loop waits
  if (realtime_ && !serve::make_priority_inheriting(mutex_))
    ROS_WARN("adr sim: the state mutex does not inherit priority on this system");
  if (!status.ok()) {
    ROS_WARN("adr sim: %s: %s; the loop runs %s, memory %s (~realtime_required false)",
             name.c_str(), status.message().c_str(),
             realtime_ ? "SCHED_FIFO" : "at normal priority",
             status.memory_locked ? "locked" : "not locked");
    return true;
  }
  ROS_INFO("adr sim: %s: the real-time loop runs SCHED_FIFO %d, memory locked", name.c_str(),
           realtime_priority_);
  return true;
}

void SimNode::stop() {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  stop_ = true;
  wake_.notify_all();
}

long SimNode::control_steps() const {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  return control_steps_;
}

void SimNode::run() {
  if (!env_)
    return;
  ros::AsyncSpinner spinner(2, &callback_queue_);
  spinner.start();
  {
    std::unique_lock<std::recursive_mutex> lock(mutex_);
    if (wait_for_result_subscribers_locked(lock)) {
      start_episode_locked(first_seed_);
      if (mode_ == Mode::kLockstep) {
        run_lockstep(lock);
      } else {
        run_realtime(lock);
      }
    }
    stop_ = true;
    wake_.notify_all();
  }
  spinner.stop();
}

bool SimNode::wait_for_result_subscribers_locked(std::unique_lock<std::recursive_mutex>& lock) {
  const ros::WallTime start = ros::WallTime::now();
  ros::WallTime last_message;
  while (static_cast<int>(result_pub_.getNumSubscribers()) < wait_for_result_subscribers_) {
    if (stop_ || !ros::ok())
      return false;
    // quiet for the usual second of start-up, then a line every 5 s
    if ((ros::WallTime::now() - start).toSec() > 2.0 && throttle(last_message, 5.0)) {
      ROS_INFO(
          "adr sim: waiting for %d subscriber(s) of %s before the first episode (%u so far; "
          "~wait_for_result_subscribers)",
          wait_for_result_subscribers_, result_pub_.getTopic().c_str(),
          result_pub_.getNumSubscribers());
    }
    wake_.wait_for(lock, std::chrono::milliseconds(10));
  }
  return true;
}

bool SimNode::limits_reached_locked() const {
  return (max_episodes_ > 0 && episodes_done_ >= max_episodes_) ||
         (max_control_steps_ > 0 && control_steps_ >= max_control_steps_);
}

ros::Time SimNode::stamp_locked() const {
  return use_sim_time_ ? sim_time_ : ros::Time::now();
}

// Lockstep: publish an observation, wait for the action answering it, step; repeat.
void SimNode::run_lockstep(std::unique_lock<std::recursive_mutex>& lock) {
  const auto timeout = std::chrono::duration<double>(lockstep_timeout_);
  while (!stop_ && ros::ok() && !limits_reached_locked()) {
    if (paused_ || waiting_reset_) {
      if (service_steps_ > 0 && !waiting_reset_) {
        --service_steps_;
        step_locked(held_action_);
        if (service_steps_ == 0)
          wake_.notify_all();
      } else {
        if (service_steps_ > 0) {  // episode ended while stepping on request
          service_steps_ = 0;
          wake_.notify_all();
        }
        wake_.wait_for(lock, std::chrono::milliseconds(100));
      }
      continue;
    }
    if (answer_ready_) {
      answer_ready_ = false;
      step_locked(answer_);
      continue;
    }
    const bool woken = wake_.wait_for(lock, timeout, [this] {
      return answer_ready_ || stop_ || paused_ || waiting_reset_ || service_steps_ > 0;
    });
    if (!woken && ros::ok()) {
      ++timeouts_;
      if (throttle(last_timeout_warning_, 5.0)) {
        ROS_WARN(
            "adr sim: lockstep: no action answered the observation stamped %.4f "
            "within %.3f s (is a policy publishing on '%s' or '%s'?); publishing "
            "it again (%ld timeouts so far)",
            last_observation_stamp_.toSec(), lockstep_timeout_, action_sub_.getTopic().c_str(),
            command_sub_.getTopic().c_str(), timeouts_);
      }
      // the same observation, same stamp, after the joint states of the same stamp (a policy
      // that composes them may have subscribed after their first publication); tf is not
      // repeated (a listener warns about a repeated stamp)
      joint_pub_.publish(joint_msg_);
      observation_pub_.publish(observation_);
    }
  }
}

// Real time: fixed rate (control period / real-time factor), zero-order hold of the latest
// action; the measured real-time factor is published once per wall second.
void SimNode::run_realtime(std::unique_lock<std::recursive_mutex>& lock) {
  if (realtime_) {
    // this thread only: the spinner threads started before it stay at normal priority
    serve::name_current_thread("adr_sim_loop");
    const std::string error = serve::make_current_thread_fifo(realtime_priority_);
    serve::prefault_stack();
    if (!error.empty())
      ROS_ERROR("adr sim: the real-time loop stays at normal priority: %s", error.c_str());
  }
  const ros::WallDuration period(env_->control_period() / real_time_factor_);
  ros::WallTime next = ros::WallTime::now();
  ros::WallTime window_wall = next;
  ros::Time window_sim = sim_time_;
  while (!stop_ && ros::ok() && !limits_reached_locked()) {
    next += period;
    lock.unlock();
    const ros::WallTime now = ros::WallTime::now();
    if (next > now) {
      (next - now).sleep();
    } else if ((now - next).toSec() > 10 * period.toSec()) {
      next = now;  // fell far behind: do not try to catch up
    }
    lock.lock();
    if (paused_ || waiting_reset_) {
      while (service_steps_ > 0 && !waiting_reset_) {
        --service_steps_;
        step_locked(held_action_);
      }
      service_steps_ = 0;
      wake_.notify_all();
    } else {
      step_locked(answer_ready_ ? answer_ : held_action_);
      if (env_->last_result().action_rejected)
        answer_ready_ = false;
    }
    const ros::WallTime wall = ros::WallTime::now();
    const double elapsed = (wall - window_wall).toSec();
    if (elapsed >= 1.0) {
      std_msgs::Float64 factor;
      factor.data = (sim_time_ - window_sim).toSec() / elapsed;
      rtf_pub_.publish(factor);
      ROS_INFO_THROTTLE(10.0, "adr sim: real-time factor %.3f (target %.3f)", factor.data,
                        real_time_factor_);
      window_wall = wall;
      window_sim = sim_time_;
    }
  }
}

void SimNode::step_locked(const Eigen::VectorXd& action) {
  const sim::StepResult& result = env_->step(action);
  if (result.action_rejected) {
    ++rejected_total_;
    if (throttle(last_reject_warning_, 1.0)) {
      const bool wrong_size = action.size() != env_->action_dim();
      ROS_WARN(
          "adr sim: rejected an action (%s: %ld values, expected %d finite values); holding "
          "the previous action (%d rejected this episode, %ld in total)",
          wrong_size ? "wrong length" : "NaN or Inf", static_cast<long>(action.size()),
          env_->action_dim(), env_->rejected_actions(), rejected_total_);
    }
  } else if (&action != &held_action_) {
    held_action_ = action;
  }
  ++control_steps_;
  sim_time_ += ros::Duration(env_->control_period());
  if (result.done()) {
    finish_episode_locked("");
    if (auto_reset_) {
      start_episode_locked(first_seed_ + static_cast<std::uint64_t>(episode_index_));
    } else {
      waiting_reset_ = true;
      publish_state_locked(true);
    }
  } else {
    publish_new_observation_locked(false);
  }
}

void SimNode::finish_episode_locked(const std::string& reason) {
  result_pub_.publish(make_episode_result(*env_, static_cast<std::uint32_t>(episode_index_),
                                          behaviour_label_, stamp_locked(), reason));
  ++episodes_done_;
  ++episode_index_;
}

void SimNode::start_episode_locked(std::uint64_t seed) {
  // time never goes back: a new episode starts one control period after the last state
  if (control_steps_ > 0)
    sim_time_ += ros::Duration(env_->control_period());
  env_->reset(seed);
  env_->ctrl_to_action(Eigen::VectorXd::Zero(env_->action_dim())
                           .cwiseMax(env_->ctrl_low())
                           .cwiseMin(env_->ctrl_high()),
                       held_action_);
  answer_ready_ = false;
  waiting_reset_ = false;
  publish_new_observation_locked(true);
}

// A new observation: state topics, /clock, then the observation the policy answers.
void SimNode::publish_new_observation_locked(bool force_state) {
  last_observation_stamp_ = stamp_locked();
  publish_state_locked(force_state);
  if (use_sim_time_) {
    boost::shared_ptr<rosgraph_msgs::Clock>& clock = clock_pool_.next();
    clock->clock = sim_time_;
    clock_pub_.publish(clock);
  }
  // a message of the pool, published by pointer: a policy in the same nodelet manager gets it
  // without serialisation; this one stays the current observation (repeats, ~reset's answer)
  observation_ = observation_pool_.next();
  fill_observation(env_->observation(), last_observation_stamp_, *observation_);
  awaiting_answer_ = true;
  observation_pub_.publish(observation_);
}

void SimNode::publish_state_locked(bool force) {
  const ros::Time stamp = stamp_locked();
  update_joint_state(*env_, stamp, joint_msg_);
  joint_pub_.publish(joint_msg_);
  if (robot_) {
    // every robot topic of this state, the odometry (a data spec's usual trigger) last
    robot_->update(*env_, stamp);
    if (static_broadcaster_ && !static_sent_) {
      static_broadcaster_->sendTransform(robot_->static_transforms().transforms);
      static_sent_ = true;
    }
    tf_broadcaster_->sendTransform(robot_->dynamic_transforms().transforms);
    if (robot_->has_laser_scan())
      scan_pub_.publish(robot_->laser_scan());
    if (robot_->has_imu())
      imu_pub_.publish(robot_->imu());
    if (robot_->has_odometry())
      odometry_pub_.publish(robot_->odometry());
  } else if (tf_every_ > 0 && (force || control_steps_ % tf_every_ == 0)) {
    update_body_transforms(*env_, stamp, transforms_);
    tf_broadcaster_->sendTransform(transforms_);
  }
  if (markers_every_ > 0 && (force || control_steps_ % markers_every_ == 0)) {
    update_geom_markers(*env_, stamp, markers_);
    marker_pub_.publish(markers_);
  }
}

void SimNode::on_action(const adr_imitation::Action::ConstPtr& msg) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  if (mode_ == Mode::kLockstep &&
      (!awaiting_answer_ || msg->observation_stamp != last_observation_stamp_)) {
    return;  // answers an older observation
  }
  answer_ = Eigen::Map<const Eigen::VectorXd>(msg->data.data(), msg->data.size());
  answer_ready_ = true;
  awaiting_answer_ = false;
  if (!stamped_answers_) {
    stamped_answers_ = true;
    if (mode_ == Mode::kLockstep && commands_taken_ > 0) {
      ROS_WARN(
          "adr sim: the policy answers with stamped actions on %s; unstamped commands on %s "
          "are ignored from now on (%lu were taken as answers before)",
          action_sub_.getTopic().c_str(), command_sub_.getTopic().c_str(),
          static_cast<unsigned long>(commands_taken_));
    }
  }
  wake_.notify_all();
}

void SimNode::on_command(const std_msgs::Float64MultiArray::ConstPtr& msg) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  take_command_locked(Eigen::Map<const Eigen::VectorXd>(msg->data.data(), msg->data.size()));
}

void SimNode::on_twist(const geometry_msgs::Twist::ConstPtr& msg) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  robot_->action_of(*msg, &twist_action_);  // a NaN stays: the environment rejects it, counted
  take_command_locked(twist_action_);
}

void SimNode::take_command_locked(const Eigen::VectorXd& values) {
  // In lockstep an unstamped command cannot say which observation it answers: once the policy
  // has sent a stamped Action it is ignored, or a server publishing both (Action and command
  // for each observation) would have its command for observation k taken as the answer to k+1.
  if (mode_ == Mode::kLockstep && (!awaiting_answer_ || stamped_answers_))
    return;
  ++commands_taken_;
  answer_ = values;
  answer_ready_ = true;
  awaiting_answer_ = false;
  wake_.notify_all();
}

bool SimNode::on_reset(adr_imitation::Reset::Request& request,
                       adr_imitation::Reset::Response& response) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  if (env_->episode_step() > 0 && !waiting_reset_)
    finish_episode_locked("reset");
  const std::uint64_t seed =
      request.use_seed ? request.seed : first_seed_ + static_cast<std::uint64_t>(episode_index_);
  start_episode_locked(seed);
  response.success = true;
  response.message =
      "episode " + std::to_string(episode_index_) + " started with seed " + std::to_string(seed);
  response.observation = *observation_;
  wake_.notify_all();
  return true;
}

bool SimNode::on_pause(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  response.success = true;
  response.message = paused_ ? "already paused" : "paused";
  paused_ = true;
  wake_.notify_all();
  return true;
}

bool SimNode::on_unpause(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  response.success = true;
  response.message = paused_ ? "unpaused" : "was not paused";
  paused_ = false;
  if (mode_ == Mode::kLockstep && !waiting_reset_) {
    joint_pub_.publish(joint_msg_);  // the policy may have missed them
    observation_pub_.publish(observation_);
  }
  wake_.notify_all();
  return true;
}

bool SimNode::on_step(adr_imitation::Step::Request& request,
                      adr_imitation::Step::Response& response) {
  std::unique_lock<std::recursive_mutex> lock(mutex_);
  if (!paused_) {
    response.success = false;
    response.message = "~step works only while paused (call ~pause first)";
    return true;
  }
  if (waiting_reset_) {
    response.success = false;
    response.message = "the episode has ended; call ~reset first";
    return true;
  }
  const long before = control_steps_;
  service_steps_ = static_cast<int>(request.steps);
  wake_.notify_all();
  wake_.wait(lock, [this] { return service_steps_ == 0 || stop_; });
  response.steps_done = static_cast<std::uint32_t>(control_steps_ - before);
  response.success = response.steps_done == request.steps;
  response.message = response.success ? "stepped" : "stopped early (episode end or shutdown)";
  return true;
}

}  // namespace adr_imitation::ros_sim
