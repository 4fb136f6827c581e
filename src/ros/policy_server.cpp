#include "adr_imitation/ros/policy_server.h"

#include <ros/poll_manager.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Core>

#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/steady_clock.h"
#include "adr_imitation/ros/throttle.h"
#include "adr_imitation/serve/realtime.h"

namespace adr_imitation::ros_serve {

using core::steady_seconds;

namespace {

using ros_common::throttle;

std::string format_us(double seconds) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f us", seconds * 1e6);
  return text;
}

}  // namespace

namespace {

PolicyServerParams params_or_error(const ros::NodeHandle& private_node, std::string* error,
                                   std::vector<std::string>* unknown) {
  PolicyServerParams params;
  ParamsReport report = read_params(private_node, &params);
  *error = report.error;
  *unknown = std::move(report.unknown);
  return params;
}

// modification time of a file (seconds since the epoch), or -1
double modification_time(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0)
    return -1.0;
  return static_cast<double>(info.st_mtim.tv_sec) +
         1e-9 * static_cast<double>(info.st_mtim.tv_nsec);
}

}  // namespace

PolicyServerNode::PolicyServerNode(ros::NodeHandle node, ros::NodeHandle private_node,
                                   std::unique_ptr<ObservationInput> input)
    : node_(node),
      private_node_(private_node),
      params_(params_or_error(private_node, &error_, &unknown_params_)),
      start_time_(ros::WallTime::now()),
      input_(std::move(input)),
      core_(params_.safety),
      time_jumps_(params_.time_jump_forward_threshold),
      input_monitor_(params_.input),
      action_rate_(params_.expected_action_rate, params_.action_rate_tolerance),
      // named after the private namespace: the node name, also for a nodelet (whose process is
      // the manager)
      updater_(node, private_node, private_node.getNamespace()) {
  if (!error_.empty())
    return;
  for (const auto& unknown : unknown_params_)
    ROS_WARN("adr policy server: %s", unknown.c_str());
  // The act path runs on the calling thread: Eigen's products never fork a thread team here
  // (with OpenMP, every OOD evaluation would otherwise wake a team that waits for a busy core).
  Eigen::setNbThreads(1);
  if (!prepare_realtime())
    return;
  live_safety_ = params_.safety;
  if (!input_ && !make_input())
    return;
  ood_worker_ = std::make_unique<serve::OodWorker>([this](const serve::OodWorker::Score& score) {
    report_ood(score, false, background_ood_msg_, last_background_ood_warning_,
               ood_worker_->flagged());
  });

  // control side: publishers first, so that the first answer is never lost; the command's type
  // is ~data_spec_file's, else the first model's (load())
  if (params_.publish_action)
    action_pub_ = node_.advertise<adr_imitation::Action>(params_.action_topic, params_.queue_size);
  if (params_.publish_command && !params_.data_spec_file.empty()) {
    std::string why;
    std::unique_ptr<CommandOutput> command =
        CommandOutput::for_data_spec_file(params_.data_spec_file, &why);
    if (!command) {
      error_ = "~data_spec_file: " + why;
      return;
    }
    adopt_command(std::move(command));
  }
  if (params_.publish_ood)
    ood_pub_ = private_node_.advertise<adr_imitation::OodScore>("ood", 10);

  // loader side: its own queue and thread
  ros::NodeHandle loader_private(private_node_);
  loader_private.setCallbackQueue(&loader_queue_);
  ros::NodeHandle loader_public(node_);
  loader_public.setCallbackQueue(&loader_queue_);
  active_model_pub_ = loader_private.advertise<std_msgs::String>("active_model", 1, true);
  if (!params_.model_path.empty()) {
    std::string message;
    if (!load(params_.model_path, &message)) {
      error_ = "cannot load ~model_path: " + message;
      return;
    }
  }
  load_service_ =
      loader_private.advertiseService("load_policy", &PolicyServerNode::on_load_policy, this);
  if (!params_.model_updates_topic.empty() && params_.follow_model_updates) {
    model_update_sub_ = loader_public.subscribe(params_.model_updates_topic, 10,
                                                &PolicyServerNode::on_model_update, this);
  }
  start_reconfigure_server();
  loader_name_timer_ = loader_private.createWallTimer(
      ros::WallDuration(0.001),
      [](const ros::WallTimerEvent&) { serve::name_current_thread("adr_loader"); }, true);
  loader_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &loader_queue_);
  loader_spinner_->start();

  // observations, timers, diagnostics (all on the control queue, each under control_mutex_;
  // inline, observations run in the delivering thread whenever the control path is free)
  // real time: on the control queue, which the control thread serves at ~realtime_priority
  ros::NodeHandle control_node(node_);
  if (realtime_)
    control_node.setCallbackQueue(&control_queue_);
  ros::NodeHandle input_node(control_node);
  if (params_.inline_callbacks) {
    inline_queue_ = std::make_unique<ros_common::InlineCallbackQueue>(
        control_mutex_, control_node.getCallbackQueue());
    input_node.setCallbackQueue(inline_queue_.get());
  }
  input_->start(
      input_node, ros::TransportHints().tcpNoDelay(),
      [this](const ObservationSample& sample) { on_sample(sample); },
      [this](const ros::Time& now) { check_clock(now); });
  if (params_.mode == ServeMode::kFixedRate) {
    rate_timer_ = control_node.createSteadyTimer(ros::WallDuration(1.0 / params_.rate),
                                                 &PolicyServerNode::on_rate_tick, this);
  } else if (params_.watchdog_rate > 0.0) {
    // always created: stale_timeout can be switched on at run time (dynamic_reconfigure)
    watchdog_timer_ = control_node.createSteadyTimer(ros::WallDuration(1.0 / params_.watchdog_rate),
                                                     &PolicyServerNode::on_watchdog, this);
  }
  clock_timer_ =
      control_node.createSteadyTimer(ros::WallDuration(0.05), [this](const ros::SteadyTimerEvent&) {
        std::lock_guard<std::recursive_mutex> control(control_mutex_);
        check_clock(ros::Time::now(), false);  // backward steps only: see time_jump.h
        input_->poll(steady_seconds());
      });
  updater_.setHardwareID("adr_policy_server");
  updater_.add("policy server", this, &PolicyServerNode::diagnose);
  if (params_.diagnostic_period > 0.0) {
    diagnostic_timer_ = node_.createSteadyTimer(
        ros::WallDuration(params_.diagnostic_period), [this](const ros::SteadyTimerEvent&) {
          std::lock_guard<std::recursive_mutex> control(control_mutex_);
          updater_.force_update();
        });
  }
  input_timer_ =
      node_.createSteadyTimer(ros::WallDuration(0.25), &PolicyServerNode::on_input_check, this);
  if (realtime_)
    start_realtime_threads();
  ROS_INFO("adr policy server: %s, observations: %s, actions: %s%s%s%s",
           params_.mode == ServeMode::kFixedRate ? "fixed rate" : "every observation",
           input_->describe().c_str(), params_.publish_action ? action_pub_.getTopic().c_str() : "",
           params_.publish_action && params_.publish_command ? " and " : "",
           params_.publish_command ? describe_command().c_str() : "",
           params_.inline_callbacks ? " (observations handled inline)" : "");
}

bool PolicyServerNode::prepare_realtime() {
  const int priority = params_.realtime_priority;
  if (priority == 0) {
    realtime_state_ = "off (~realtime_priority 0)";
    return true;
  }
  const serve::RealtimeStatus status = serve::prepare_realtime(priority);
  const std::string name = "~realtime_priority " + std::to_string(priority);
  if (!status.ok() && params_.realtime_required) {
    error_ = name + ": " + status.message() +
             "; not starting (~realtime_required true; false runs without it)";
    return false;
  }
  realtime_ = status.scheduling;
  // a mutex held by a normal-priority callback (diagnostics) lends it the act path's priority
  if (realtime_ && !serve::make_priority_inheriting(control_mutex_))
    ROS_WARN("adr policy server: the control mutex does not inherit priority on this system");
  // what is in force, for the log and diagnostics
  realtime_state_ = realtime_ ? "SCHED_FIFO " + std::to_string(priority) : "normal priority";
  realtime_state_ += status.memory_locked ? ", memory locked" : ", memory not locked";
  if (!status.ok()) {
    ROS_WARN("adr policy server: %s: %s; running with %s (~realtime_required false)", name.c_str(),
             status.message().c_str(), realtime_state_.c_str());
    realtime_state_ += " (" + status.message() + ")";
    return true;
  }
  ROS_INFO(
      "adr policy server: %s: the act path (control thread, network thread, inline delivery) "
      "runs SCHED_FIFO %d, memory locked; loader, OOD worker and diagnostics at normal "
      "priority",
      name.c_str(), priority);
  return true;
}

void PolicyServerNode::start_realtime_threads() {
  control_running_ = true;
  control_thread_ = std::thread([this] {
    serve::name_current_thread("adr_act");
    ensure_realtime_thread("control thread");
    while (control_running_.load(std::memory_order_acquire) && ros::ok())
      control_queue_.callAvailable(ros::WallDuration(0.1));
  });
  // roscpp's network thread calls its listeners on every poll (at least every 100 ms)
  poll_listener_ = ros::PollManager::instance()->addPollThreadListener([this] {
    if (!poll_thread_switched_.exchange(true, std::memory_order_acq_rel)) {
      serve::name_current_thread("ros_poll");
      ensure_realtime_thread("network thread");
    }
  });
}

void PolicyServerNode::ensure_realtime_thread(const char* role) {
  // per thread: the highest priority this thread was switched to (raise only)
  static thread_local int switched_priority = 0;
  const int priority = params_.realtime_priority;
  if (!realtime_ || switched_priority >= priority)
    return;
  switched_priority = priority;
  const std::string error = serve::make_current_thread_fifo(priority);
  serve::prefault_stack();
  if (!error.empty()) {
    ROS_ERROR("adr policy server: the %s stays at %s: %s", role,
              serve::describe_current_thread_scheduling().c_str(), error.c_str());
  } else {
    ROS_INFO("adr policy server: the %s runs %s", role,
             serve::describe_current_thread_scheduling().c_str());
  }
}

PolicyServerNode::~PolicyServerNode() {
  // the real-time threads first: no act while members go
  if (poll_listener_.connected())
    ros::PollManager::instance()->removePollThreadListener(poll_listener_);
  control_running_ = false;
  if (control_thread_.joinable())
    control_thread_.join();
  // then: no observation may arrive (inline, from a publisher's thread) while members go
  if (input_)
    input_->stop();
  ood_worker_.reset();  // joins the OOD thread before the publishers it uses go
  if (loader_spinner_)
    loader_spinner_->stop();
}

void PolicyServerNode::spin() {
  ros::spin();
}

bool PolicyServerNode::load(const std::string& path, std::string* message) {
  std::lock_guard<std::mutex> lock(load_mutex_);
  serve::LoadExpectation expectation;
  expectation.observation_dim = accepted_observation_dim_;
  expectation.action_dim = accepted_action_dim_;
  ObservationInput* input = input_.get();
  expectation.check_data_spec = [input](const core::Model& model) {
    return input ? input->check_model(model) : std::string();
  };
  serve::LoadResult result = serve::load_served_policy(path, live_safety_, expectation);
  // the command: the first model's fixes it, later ones must publish the same
  std::unique_ptr<CommandOutput> command;
  if (result.ok && params_.publish_command) {
    std::string why;
    if (command_output_)
      why = command_output_->check_model(result.policy->model);
    else
      command = CommandOutput::for_model(result.policy->model, &why);
    if (!why.empty()) {
      result.ok = false;
      result.message = path + ": " + why;
    }
  }
  if (!result.ok) {
    {
      std::lock_guard<std::mutex> info(info_mutex_);
      ++loads_failed_;
      last_load_message_ = "rejected " + result.message;
    }
    ROS_WARN("adr policy server: %s; keeping the running policy", result.message.c_str());
    *message = result.message + (accepted_action_dim_ > 0 ? " (the running policy keeps serving)"
                                                          : " (no policy is loaded)");
    return false;
  }
  accepted_observation_dim_ = result.policy->observation_dim();
  accepted_action_dim_ = result.policy->action_dim();
  const std::string summary = result.policy->summary();
  std::string ood = "no OOD monitor (the model has no density models)";
  if (result.policy->ood) {
    char text[128];
    std::snprintf(text, sizeof(text), "OOD threshold %.3f (%s)", result.policy->ood_threshold,
                  result.policy->ood_threshold_calibrated       ? "calibrated"
                  : std::isfinite(result.policy->ood_threshold) ? "~ood_threshold"
                                                                : "none: scores only");
    ood = text;
  }
  active_model_ = std::make_shared<const core::Model>(result.policy->model);
  active_path_ = result.policy->path;
  active_checksum_ = result.policy->checksum;
  if (command)
    adopt_command(std::move(command));  // before the control path can act with the policy
  core_.slot().publish(std::move(result.policy));
  {
    std::lock_guard<std::mutex> info(info_mutex_);
    ++loads_ok_;
    active_summary_ = summary;
    last_load_message_ = "loaded " + summary;
  }
  std_msgs::String active;
  active.data = path;
  active_model_pub_.publish(active);
  ROS_INFO("adr policy server: loaded %s; %s", summary.c_str(), ood.c_str());
  *message = "loaded " + summary + "; " + ood;
  return true;
}

bool PolicyServerNode::on_load_policy(adr_imitation::LoadPolicy::Request& request,
                                      adr_imitation::LoadPolicy::Response& response) {
  response.success = load(request.path, &response.message);
  std::lock_guard<std::mutex> info(info_mutex_);
  response.summary = active_summary_;
  return true;
}

void PolicyServerNode::on_model_update(const std_msgs::String::ConstPtr& msg) {
  // Precedence: a model given at start-up is not replaced by an announcement of a file written
  // before this server started (typically the trainer's latched, older announcement).
  if (!params_.model_path.empty()) {
    const double written = modification_time(msg->data);
    if (written >= 0.0 && written < start_time_.toSec()) {
      {
        std::lock_guard<std::mutex> info(info_mutex_);
        ++ignored_announcements_;
      }
      ROS_INFO(
          "adr policy server: ignoring the announced model %s: written before this server "
          "started, and ~model_path (%s) takes precedence over older announcements",
          msg->data.c_str(), params_.model_path.c_str());
      return;
    }
  }
  std::string message;
  ROS_INFO("adr policy server: new model announced on %s: %s", model_update_sub_.getTopic().c_str(),
           msg->data.c_str());
  load(msg->data, &message);
}

void PolicyServerNode::check_clock(const ros::Time& now, bool at_observation) {
  const serve::TimeJump jump = time_jumps_.update(now.toSec(), steady_seconds(), at_observation);
  if (jump == serve::TimeJump::kNone)
    return;
  input_->reset();
  core_.reset_input();
  newest_stamp_ = ros::Time();
  ROS_WARN(
      "adr policy server: ROS time jumped %s from %.3f s to %.3f s (a simulator restart or a new "
      "bag replay?); cleared the stored observations, the policy serves again from the next "
      "complete observation (%lu backward, %lu forward jumps so far)",
      jump == serve::TimeJump::kBackward ? "back" : "forward", time_jumps_.last_jump_from(),
      time_jumps_.last_jump_to(), static_cast<unsigned long>(time_jumps_.backward_jumps()),
      static_cast<unsigned long>(time_jumps_.forward_jumps()));
}

void PolicyServerNode::on_sample(const ObservationSample& sample) {
  // an observation delivered inline runs the act on the delivering thread: at the act path's
  // priority from its first one on (a no-op on the threads already switched)
  ensure_realtime_thread("thread delivering observations inline");
  const double start = steady_seconds();
  if (sample.timeline_restarted) {
    core_.reset_input();
    ++timeline_restarts_;
    ROS_WARN(
        "adr policy server: observation stamps went back in time (now %.4f; a bag replayed "
        "again or a restarted driver?); restarted the pairing of the sources",
        sample.stamp.toSec());
  }
  observation_rate_.tick();
  input_monitor_.tick(start);
  newest_stamp_ = sample.stamp;
  if (params_.mode == ServeMode::kEveryObservation) {
    const serve::StepResult& result = sample.failure == serve::GuardEvent::kNone
                                          ? core_.on_observation(sample.values, sample.size, start)
                                          : core_.on_invalid_observation(sample.failure, start);
    publish(result, sample.stamp);
    if (result.publish)
      latency_.record(steady_seconds() - start);
    report(result, sample.stamp, &sample);
    after_publish(result, sample.stamp);
    return;
  }
  serve::StepResult rejected;
  if (sample.failure == serve::GuardEvent::kNone) {
    rejected.event = core_.store_observation(sample.values, sample.size, start);
  } else {
    core_.reject_observation(sample.failure);
    rejected.event = sample.failure;
  }
  if (rejected.event != serve::GuardEvent::kNone)
    report(rejected, sample.stamp, &sample);
}

void PolicyServerNode::on_rate_tick(const ros::SteadyTimerEvent&) {
  std::lock_guard<std::recursive_mutex> control(control_mutex_);
  const double start = steady_seconds();
  const serve::StepResult& result = core_.on_tick(start);
  publish(result, newest_stamp_);
  if (result.publish)
    latency_.record(steady_seconds() - start);
  report(result, newest_stamp_, nullptr);
  after_publish(result, newest_stamp_);
}

void PolicyServerNode::on_watchdog(const ros::SteadyTimerEvent&) {
  std::lock_guard<std::recursive_mutex> control(control_mutex_);
  const serve::StepResult& result = core_.on_watchdog(steady_seconds());
  publish(result, newest_stamp_);
  report(result, newest_stamp_, nullptr);
}

void PolicyServerNode::on_input_check(const ros::SteadyTimerEvent&) {
  std::lock_guard<std::recursive_mutex> control(control_mutex_);
  const double now = steady_seconds();
  const bool serving = core_.policy() != nullptr;
  const bool action_rate_was_outside = action_rate_.outside();
  if (action_rate_.update(now, serving)) {
    const std::string actions = describe_action_rate();
    if (action_rate_.outside()) {
      ROS_WARN("adr policy server: %s", actions.c_str());
    } else if (action_rate_was_outside) {
      ROS_INFO("adr policy server: action rate back in the band: %s", actions.c_str());
    }
  }
  if (serving)
    input_monitor_.start(now);  // the grace period runs from the first policy on
  const bool was_warning = input_monitor_.warning();
  if (!input_monitor_.update(now))
    return;
  const std::string source = input_->describe();
  if (input_monitor_.warning()) {
    ROS_WARN("adr policy server: %s", input_monitor_.describe(source).c_str());
  } else if (was_warning) {
    ROS_INFO("adr policy server: input back: %s from %s", input_monitor_.describe(source).c_str(),
             source.c_str());
  }
}

// the OOD score of the step, now that its action is out
void PolicyServerNode::after_publish(const serve::StepResult& result, const ros::Time& stamp) {
  const serve::ServedPolicy* policy = core_.policy();
  if (policy == nullptr)
    return;
  if (result.ood.evaluated) {
    // ood_safe_action: scored inline, before the action
    serve::OodWorker::Score score;
    score.ood = result.ood;
    score.threshold = policy->ood_threshold;
    score.max_support = policy->config.ood_max_state_support;
    score.stamp = stamp.toSec();
    report_ood(score, true, ood_msg_, last_ood_warning_, core_.counters().ood_steps);
  } else if (result.ood_pending) {
    ood_worker_->submit(*policy, policy->ood_observation.data(), policy->ood_action.data(),
                        stamp.toSec());
  }
}

void PolicyServerNode::adopt_command(std::unique_ptr<CommandOutput> command) {
  command->advertise(node_, params_.command_topic, static_cast<std::uint32_t>(params_.queue_size));
  command_output_ = std::move(command);
  command_.store(command_output_.get(), std::memory_order_release);
}

std::string PolicyServerNode::describe_command() const {
  if (!params_.publish_command)
    return "off (~publish_command false)";
  const CommandOutput* command = command_.load(std::memory_order_acquire);
  return command != nullptr
             ? command->describe() + " on " + command->topic()
             : node_.resolveName(params_.command_topic) + " (type: the first model's)";
}

std::string PolicyServerNode::describe_action_rate() const {
  return action_rate_.describe("published actions", "expected_action_rate, action_rate_tolerance");
}

void PolicyServerNode::publish(const serve::StepResult& result, const ros::Time& stamp) {
  if (!result.publish)
    return;
  action_rate_.tick(steady_seconds());
  const ros::Time now = ros::Time::now();
  // messages of a pool, published by pointer (no serialisation to a simulator or controller
  // in the same nodelet manager; refilling a pooled message does not allocate)
  if (CommandOutput* command = command_.load(std::memory_order_acquire))
    command->publish(result.action, static_cast<std::size_t>(result.action_dim), stamp);
  if (params_.publish_action) {
    boost::shared_ptr<adr_imitation::Action>& action = action_pool_.next();
    action->header.stamp = now;
    action->observation_stamp = stamp;
    action->data.assign(result.action, result.action + result.action_dim);
    action_pub_.publish(action);
  }
}

void PolicyServerNode::report_ood(const serve::OodWorker::Score& score, bool safe_action,
                                  adr_imitation::OodScore& msg, ros::WallTime& last_warning,
                                  std::uint64_t flagged) {
  const serve::OodEvaluation& ood = score.ood;
  if (!ood.evaluated)
    return;
  if (params_.publish_ood) {
    msg.header.stamp = ros::Time(score.stamp);
    msg.log_density = ood.log_density;
    msg.state_support = ood.state_support;
    msg.threshold = score.threshold;
    msg.out_of_distribution = ood.out_of_distribution;
    ood_pub_.publish(msg);
  }
  if (!ood.out_of_distribution || !throttle(last_warning, 1.0))
    return;
  char why[256];
  if (ood.low_density && ood.outside_support) {
    std::snprintf(why, sizeof(why),
                  "log P*(pi(s)|s) = %.3f below the threshold %.3f, and the state %.2f std "
                  "outside the training data (limit %.2f)",
                  ood.log_density, score.threshold, ood.state_support, score.max_support);
  } else if (ood.low_density) {
    std::snprintf(why, sizeof(why),
                  "log P*(pi(s)|s) = %.3f below the threshold %.3f (the state is %.2f std "
                  "outside the training data)",
                  ood.log_density, score.threshold, ood.state_support);
  } else {
    std::snprintf(why, sizeof(why),
                  "the state is %.2f std outside the training data's range "
                  "(~ood_max_state_support %.2f; log P*(pi(s)|s) = %.3f, threshold %.3f)",
                  ood.state_support, score.max_support, ood.log_density, score.threshold);
  }
  ROS_WARN(
      "adr policy server: state out of distribution: %s%s (%lu OOD evaluations flagged so "
      "far)",
      why, safe_action ? "; publishing the safe action" : "", static_cast<unsigned long>(flagged));
}

void PolicyServerNode::report(const serve::StepResult& result, const ros::Time& stamp,
                              const ObservationSample* sample) {
  const serve::ServedPolicy* policy = core_.policy();
  if (result.swapped && policy != nullptr)
    ROS_INFO("adr policy server: now serving %s", policy->summary().c_str());
  const int event = static_cast<int>(result.event);
  if (result.event == serve::GuardEvent::kNone || policy == nullptr ||
      !throttle(last_warning_[event], 1.0)) {
    return;
  }
  const serve::SafetyConfig& settings = core_.config();
  const char* safe = serve::safe_action_mode_name(settings.safe_action);
  const unsigned long count = static_cast<unsigned long>(core_.counters().count(result.event));
  const std::string source =
      sample != nullptr && sample->failed_source != nullptr ? *sample->failed_source : "";
  switch (result.event) {
    case serve::GuardEvent::kNonFiniteObservation:
      ROS_WARN(
          "adr policy server: dropped the observation stamped %.4f: NaN or Inf values%s%s; "
          "published the safe action (%s) instead (%lu so far)",
          stamp.toSec(), source.empty() ? "" : " from ", source.c_str(), safe, count);
      break;
    case serve::GuardEvent::kWrongLength:
      if (!source.empty()) {
        ROS_WARN(
            "adr policy server: dropped the observation stamped %.4f: %s does not have the "
            "values the data spec selects (a joint or field missing, or an array of another "
            "length); published the safe action (%s) instead (%lu so far)",
            stamp.toSec(), source.c_str(), safe, count);
      } else {
        ROS_WARN(
            "adr policy server: dropped the observation stamped %.4f: %zu values, the model "
            "expects %d; published the safe action (%s) instead (%lu so far)",
            stamp.toSec(), sample != nullptr ? sample->size : std::size_t{0},
            policy->observation_dim(), safe, count);
      }
      break;
    case serve::GuardEvent::kStale:
      ROS_WARN(
          "adr policy server: no valid observation for more than %.3f s (~stale_timeout); "
          "publishing the safe action (%s) until fresh input returns (%lu so far)",
          settings.stale_timeout, safe, count);
      break;
    case serve::GuardEvent::kIncompleteObservation: {
      // a tf source says why (tf2's reason), a message source has no message within max_slop
      const std::string why = sample != nullptr && sample->failure_reason != nullptr
                                  ? ": " + *sample->failure_reason
                                  : " has no message within max_slop";
      ROS_WARN(
          "adr policy server: could not compose the observation stamped %.4f (%s%s); published "
          "the safe action (%s) (%lu so far)",
          stamp.toSec(), source.empty() ? "a data-spec source" : source.c_str(), why.c_str(), safe,
          count);
      break;
    }
    case serve::GuardEvent::kNonFiniteAction:
      ROS_WARN("adr policy server: the policy produced NaN/Inf; published the safe action (%s)",
               safe);
      break;
    default:
      break;
  }
}

void PolicyServerNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  using diagnostic_msgs::DiagnosticStatus;
  const double now = steady_seconds();
  observation_rate_value_ = observation_rate_.rate(now);
  const serve::ServedPolicy* policy = core_.policy();
  const serve::GuardCounters& counters = core_.counters();
  const bool stale = core_.stale(now);
  if (policy == nullptr) {
    status.summary(DiagnosticStatus::ERROR, "no policy loaded (call ~load_policy)");
  } else if (stale) {
    status.summary(DiagnosticStatus::WARN, "input stale: publishing the safe action");
  } else if (input_monitor_.warning()) {
    status.summary(DiagnosticStatus::WARN, input_monitor_.describe(input_->describe()));
  } else if (action_rate_.outside()) {
    status.summary(DiagnosticStatus::WARN, describe_action_rate());
  } else if (policy->config.ood_safe_action ? core_.out_of_distribution()
                                            : ood_worker_->out_of_distribution()) {
    status.summary(DiagnosticStatus::WARN, "state out of distribution");
  } else {
    status.summary(DiagnosticStatus::OK, "serving");
  }
  {
    std::lock_guard<std::mutex> info(info_mutex_);
    status.add("last load", last_load_message_);
    status.add("loads ok", loads_ok_);
    status.add("loads failed", loads_failed_);
    status.add("ignored model announcements (older than ~model_path)", ignored_announcements_);
    status.add("reconfigurations", reconfigurations_);
    status.add("reconfigurations refused", reconfigurations_refused_);
    status.add("last refused reconfiguration", last_refused_reconfiguration_);
    status.add("limits", last_reconfigure_message_.empty() ? describe_limits(params_.safety)
                                                           : last_reconfigure_message_);
  }
  if (inline_queue_) {
    status.add("observations handled inline", inline_queue_->inline_calls());
    status.add("observations queued (control path busy)", inline_queue_->queued_calls());
  }
  status.add("unknown parameters", unknown_params_.size());
  for (std::size_t i = 0; i < unknown_params_.size(); ++i)
    status.add("unknown parameter " + std::to_string(i + 1), unknown_params_[i]);
  status.add("time jumps backward", time_jumps_.backward_jumps());
  status.add("time jumps forward", time_jumps_.forward_jumps());
  status.add("observation timeline restarts", timeline_restarts_);
  status.add("compute threads", Eigen::nbThreads());
  status.add("real time", realtime_state_);
  status.add("locked memory (kB)", serve::locked_memory_kb());
  status.add("observations from", input_ ? input_->describe() : std::string());
  status.add("command", describe_command());
  status.add("mode", params_.mode == ServeMode::kFixedRate ? "fixed_rate" : "every_observation");
  if (policy != nullptr) {
    status.add("model", policy->summary());
    status.add("model path", policy->path);
    char crc[16];
    std::snprintf(crc, sizeof(crc), "%08x", policy->checksum);
    status.add("model crc32", crc);
    for (const auto& [key, value] : policy->model.training_config) {
      if (key == "algorithm" || key == "seed" || key == "preset")
        status.add("training " + key, value);
    }
    const core::DatasetSummary& data = policy->model.dataset_summary;
    status.add("training samples", data.samples);
    status.add("training demonstration samples", data.demonstration_samples);
    status.add("training episodes", data.episodes);
    if (data.has_rewards) {
      status.add("training mean demonstration return", data.mean_demonstration_return);
      status.add("training mean suboptimal return", data.mean_suboptimal_return);
    }
    for (const auto& [name, value] : policy->model.metrics)
      status.add("metric " + name, value);
  }
  status.add("observation rate (Hz)", observation_rate_value_);
  status.add("input", input_monitor_.describe(input_ ? input_->describe() : std::string()));
  status.add("expected observation rate (Hz)", params_.input.expected_rate);
  status.add("action rate (Hz)", action_rate_.rate());
  status.add("actions", describe_action_rate());
  status.add("expected action rate (Hz)", params_.expected_action_rate);
  const serve::LatencySummary latency = latency_.summary();
  status.add("latency p50 (observation in -> action out)", format_us(latency.p50));
  status.add("latency p99", format_us(latency.p99));
  status.add("latency max (window)", format_us(latency.max));
  status.add("latency max (ever)", format_us(latency.max_ever));
  const serve::LatencySummary compute = core_.compute_time().summary();
  status.add("act p50 (guards + policy + OOD)", format_us(compute.p50));
  status.add("act p99", format_us(compute.p99));
  status.add("observations", counters.observations);
  status.add("policy actions", counters.count(serve::GuardEvent::kNone));
  for (int e = 1; e < static_cast<int>(serve::GuardEvent::kCount); ++e) {
    const auto event = static_cast<serve::GuardEvent>(e);
    status.add(std::string("safe actions: ") + serve::guard_event_name(event),
               counters.count(event));
  }
  status.add("rejected observations: non_finite",
             counters.rejected[static_cast<int>(serve::GuardEvent::kNonFiniteObservation)]);
  status.add("rejected observations: wrong_length",
             counters.rejected[static_cast<int>(serve::GuardEvent::kWrongLength)]);
  status.add("rejected observations: incomplete",
             counters.rejected[static_cast<int>(serve::GuardEvent::kIncompleteObservation)]);
  status.add("clamped actions", counters.clamped);
  status.add("rate limited actions", counters.rate_limited);
  status.add("stale periods", counters.stale_periods);
  status.add("input stale", stale);
  status.add("policy swaps", counters.policy_swaps);
  status.add("settings updates adopted", counters.settings_updates);
  if (policy != nullptr && policy->ood) {
    // inline scores (ood_safe_action) and the worker's
    const bool inline_scores = policy->config.ood_safe_action;
    status.add("ood log density",
               inline_scores ? core_.last_ood_log_density() : ood_worker_->last_log_density());
    status.add("ood state support",
               inline_scores ? core_.last_state_support() : ood_worker_->last_state_support());
    status.add("ood threshold", policy->ood_threshold);
    status.add("ood threshold source",
               policy->ood_threshold_calibrated ? "calibrated from the model" : "~ood_threshold");
    status.add("ood out of distribution",
               inline_scores ? core_.out_of_distribution() : ood_worker_->out_of_distribution());
    status.add("ood evaluations", counters.ood_evaluations + ood_worker_->evaluations());
    status.add("ood steps flagged", counters.ood_steps + ood_worker_->flagged());
    status.add("ood steps not scored (monitor behind)", ood_worker_->dropped());
    status.add("ood computed", inline_scores ? "before each action (ood_safe_action)"
                                             : "after each action, on a nice-19 thread");
  } else {
    status.add("ood monitor", "off (no density models in the model, or ~ood_enabled false)");
  }
}

}  // namespace adr_imitation::ros_serve
