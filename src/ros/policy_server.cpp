#include "adr_imitation/ros/policy_server.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "adr_imitation/core/model_file.h"

namespace adr_imitation::ros_serve {

namespace {

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Wall-clock throttling (ROS_*_THROTTLE follows /clock, which may stand still or race).
bool throttle(ros::WallTime& last, double period) {
  const ros::WallTime now = ros::WallTime::now();
  if (!last.isZero() && (now - last).toSec() < period)
    return false;
  last = now;
  return true;
}

// a list parameter given as a list or as one number
bool read_list(const ros::NodeHandle& node, const std::string& name, std::vector<double>* out,
               std::string* error) {
  if (!node.hasParam(name))
    return true;
  double scalar = 0.0;
  if (node.getParam(name, *out))
    return true;
  if (node.getParam(name, scalar)) {
    out->assign(1, scalar);
    return true;
  }
  *error = "~" + name + " must be a number or a list of numbers";
  return false;
}

std::string format_us(double seconds) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f us", seconds * 1e6);
  return text;
}

}  // namespace

std::string read_params(const ros::NodeHandle& p, PolicyServerParams* params) {
  PolicyServerParams& out = *params;
  p.param<std::string>("model_path", out.model_path, out.model_path);
  std::string mode = "every_observation";
  p.param<std::string>("mode", mode, mode);
  if (mode == "every_observation") {
    out.mode = ServeMode::kEveryObservation;
  } else if (mode == "fixed_rate") {
    out.mode = ServeMode::kFixedRate;
  } else {
    return "~mode must be 'every_observation' or 'fixed_rate', got '" + mode + "'";
  }
  p.param("rate", out.rate, out.rate);
  if (out.mode == ServeMode::kFixedRate && !(out.rate > 0.0 && std::isfinite(out.rate)))
    return "~rate must be > 0 Hz in fixed_rate mode";
  p.param("watchdog_rate", out.watchdog_rate, out.watchdog_rate);
  p.param<std::string>("observation_input", out.observation_input, out.observation_input);
  if (out.observation_input != "auto" && out.observation_input != "observation_message" &&
      out.observation_input != "data_spec") {
    return "~observation_input must be 'auto', 'observation_message' or 'data_spec', got '" +
           out.observation_input + "'";
  }
  p.param<std::string>("data_spec_file", out.data_spec_file, out.data_spec_file);
  p.param<std::string>("trigger_topic", out.trigger_topic, out.trigger_topic);
  p.param<std::string>("observation_topic", out.observation_topic, out.observation_topic);
  p.param<std::string>("action_topic", out.action_topic, out.action_topic);
  p.param<std::string>("command_topic", out.command_topic, out.command_topic);
  p.param("publish_action", out.publish_action, out.publish_action);
  p.param("publish_command", out.publish_command, out.publish_command);
  p.param<std::string>("model_updates_topic", out.model_updates_topic, out.model_updates_topic);
  p.param("queue_size", out.queue_size, out.queue_size);
  if (out.queue_size < 1)
    return "~queue_size must be >= 1";
  p.param("publish_ood", out.publish_ood, out.publish_ood);
  p.param("diagnostic_period", out.diagnostic_period, out.diagnostic_period);

  serve::SafetyConfig& safety = out.safety;
  p.param("stale_timeout", safety.stale_timeout, safety.stale_timeout);
  std::string safe_action = serve::safe_action_mode_name(safety.safe_action);
  p.param<std::string>("safe_action", safe_action, safe_action);
  if (!serve::parse_safe_action_mode(safe_action, &safety.safe_action))
    return "~safe_action must be 'hold_last', 'zero' or 'fixed', got '" + safe_action + "'";
  std::string error;
  if (!read_list(p, "safe_action_values", &safety.fixed_action, &error) ||
      !read_list(p, "action_min", &safety.action_min, &error) ||
      !read_list(p, "action_max", &safety.action_max, &error) ||
      !read_list(p, "max_action_change", &safety.max_change, &error)) {
    return error;
  }
  p.param("clamp", safety.clamp, safety.clamp);
  p.param("ood_enabled", safety.ood_enabled, safety.ood_enabled);
  if (p.hasParam("ood_threshold") && !p.getParam("ood_threshold", safety.ood_threshold))
    return "~ood_threshold must be a number (leave it unset for the calibrated default)";
  p.param("ood_margin", safety.ood_margin, safety.ood_margin);
  p.param("ood_max_state_support", safety.ood_max_state_support, safety.ood_max_state_support);
  p.param("ood_samples", safety.ood_samples, safety.ood_samples);
  p.param("ood_every", safety.ood_every, safety.ood_every);
  p.param("ood_safe_action", safety.ood_safe_action, safety.ood_safe_action);
  int seed = static_cast<int>(safety.ood_seed);
  p.param("ood_seed", seed, seed);
  safety.ood_seed = static_cast<std::uint64_t>(seed);
  if (const std::string check = safety.check(); !check.empty())
    return "~" + check;
  return {};
}

namespace {

bool read_text(const std::string& path, std::string* text) {
  std::ifstream file(path);
  if (!file)
    return false;
  std::ostringstream buffer;
  buffer << file.rdbuf();
  *text = buffer.str();
  return true;
}

PolicyServerParams params_or_error(const ros::NodeHandle& private_node, std::string* error) {
  PolicyServerParams params;
  *error = read_params(private_node, &params);
  return params;
}

}  // namespace

PolicyServerNode::PolicyServerNode(ros::NodeHandle node, ros::NodeHandle private_node,
                                   std::unique_ptr<ObservationInput> input)
    : node_(node),
      private_node_(private_node),
      params_(params_or_error(private_node, &error_)),
      input_(std::move(input)),
      core_(params_.safety),
      updater_(node, private_node) {
  if (!error_.empty())
    return;
  if (!input_) {
    // the data spec: from ~data_spec_file, else from the start-up model
    std::string spec_text;
    if (!params_.data_spec_file.empty()) {
      if (!read_text(params_.data_spec_file, &spec_text)) {
        error_ = "~data_spec_file: cannot read '" + params_.data_spec_file + "'";
        return;
      }
    } else if (params_.observation_input != "observation_message" && !params_.model_path.empty()) {
      core::Model model;
      const core::FileStatus status = core::load_model(params_.model_path, &model);
      if (!status.ok) {
        error_ = "cannot load ~model_path: " + status.message;
        return;
      }
      spec_text = model.data_spec;
    }
    const bool use_spec = params_.observation_input == "data_spec" ||
                          (params_.observation_input == "auto" && !spec_text.empty());
    if (use_spec) {
      if (spec_text.empty()) {
        error_ =
            "~observation_input data_spec needs ~data_spec_file or a ~model_path whose model "
            "carries a data spec";
        return;
      }
      input_ = make_data_spec_input(spec_text, params_.trigger_topic, params_.queue_size, &error_);
      if (!input_)
        return;
    } else {
      input_ = make_observation_message_input(params_.observation_topic, params_.queue_size);
    }
  }

  // control side: publishers first, so that the first answer is never lost
  if (params_.publish_action)
    action_pub_ = node_.advertise<adr_imitation::Action>(params_.action_topic, params_.queue_size);
  if (params_.publish_command)
    command_pub_ =
        node_.advertise<std_msgs::Float64MultiArray>(params_.command_topic, params_.queue_size);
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
  if (!params_.model_updates_topic.empty()) {
    model_update_sub_ = loader_public.subscribe(params_.model_updates_topic, 10,
                                                &PolicyServerNode::on_model_update, this);
  }
  loader_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &loader_queue_);
  loader_spinner_->start();

  // observations, timers, diagnostics (all on the control queue)
  input_->start(node_, ros::TransportHints().tcpNoDelay(),
                [this](const ObservationSample& sample) { on_sample(sample); });
  if (params_.mode == ServeMode::kFixedRate) {
    rate_timer_ = node_.createSteadyTimer(ros::WallDuration(1.0 / params_.rate),
                                          &PolicyServerNode::on_rate_tick, this);
  } else if (params_.safety.stale_timeout > 0.0 && params_.watchdog_rate > 0.0) {
    watchdog_timer_ = node_.createSteadyTimer(ros::WallDuration(1.0 / params_.watchdog_rate),
                                              &PolicyServerNode::on_watchdog, this);
  }
  updater_.setHardwareID("adr_policy_server");
  updater_.add("policy server", this, &PolicyServerNode::diagnose);
  if (params_.diagnostic_period > 0.0) {
    diagnostic_timer_ =
        node_.createSteadyTimer(ros::WallDuration(params_.diagnostic_period),
                                [this](const ros::SteadyTimerEvent&) { updater_.force_update(); });
  }
  ROS_INFO("adr policy server: %s, observations: %s, actions: %s%s%s",
           params_.mode == ServeMode::kFixedRate ? "fixed rate" : "every observation",
           input_->describe().c_str(), params_.publish_action ? action_pub_.getTopic().c_str() : "",
           params_.publish_action && params_.publish_command ? " and " : "",
           params_.publish_command ? command_pub_.getTopic().c_str() : "");
}

PolicyServerNode::~PolicyServerNode() {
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
  serve::LoadResult result = serve::load_served_policy(path, params_.safety, expectation);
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
  std::string message;
  ROS_INFO("adr policy server: new model announced on %s: %s", model_update_sub_.getTopic().c_str(),
           msg->data.c_str());
  load(msg->data, &message);
}

void PolicyServerNode::on_sample(const ObservationSample& sample) {
  const double start = steady_seconds();
  observation_rate_.tick();
  newest_stamp_ = sample.stamp;
  if (params_.mode == ServeMode::kEveryObservation) {
    const serve::StepResult& result = sample.failure == serve::GuardEvent::kNone
                                          ? core_.on_observation(sample.values, sample.size, start)
                                          : core_.on_invalid_observation(sample.failure, start);
    publish(result, sample.stamp);
    if (result.publish)
      latency_.record(steady_seconds() - start);
    report(result, sample.stamp, sample.size);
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
    report(rejected, sample.stamp, sample.size);
}

void PolicyServerNode::on_rate_tick(const ros::SteadyTimerEvent&) {
  const double start = steady_seconds();
  const serve::StepResult& result = core_.on_tick(start);
  publish(result, newest_stamp_);
  if (result.publish)
    latency_.record(steady_seconds() - start);
  report(result, newest_stamp_, 0);
}

void PolicyServerNode::on_watchdog(const ros::SteadyTimerEvent&) {
  const serve::StepResult& result = core_.on_watchdog(steady_seconds());
  publish(result, newest_stamp_);
  report(result, newest_stamp_, 0);
}

void PolicyServerNode::publish(const serve::StepResult& result, const ros::Time& stamp) {
  if (!result.publish)
    return;
  const ros::Time now = ros::Time::now();
  if (params_.publish_command) {
    command_msg_.data.assign(result.action, result.action + result.action_dim);
    command_pub_.publish(command_msg_);
  }
  if (params_.publish_action) {
    action_msg_.header.stamp = now;
    action_msg_.observation_stamp = stamp;
    action_msg_.data.assign(result.action, result.action + result.action_dim);
    action_pub_.publish(action_msg_);
  }
}

void PolicyServerNode::report(const serve::StepResult& result, const ros::Time& stamp,
                              std::size_t size) {
  const serve::ServedPolicy* policy = core_.policy();
  if (result.swapped && policy != nullptr)
    ROS_INFO("adr policy server: now serving %s", policy->summary().c_str());
  if (policy != nullptr && result.ood_evaluated && params_.publish_ood) {
    ood_msg_.header.stamp = stamp;
    ood_msg_.log_density = result.ood_log_density;
    ood_msg_.state_support = result.state_support;
    ood_msg_.threshold = policy->ood_threshold;
    ood_msg_.out_of_distribution = result.out_of_distribution;
    ood_pub_.publish(ood_msg_);
  }
  if (result.ood_evaluated && result.out_of_distribution && throttle(last_ood_warning_, 1.0)) {
    ROS_WARN(
        "adr policy server: state out of distribution: log P*(pi(s)|s) = %.3f below the "
        "threshold %.3f (state support %.2f std outside the data)%s (%lu OOD evaluations so far)",
        result.ood_log_density, policy->ood_threshold, result.state_support,
        params_.safety.ood_safe_action ? "; publishing the safe action" : "",
        static_cast<unsigned long>(core_.counters().ood_steps));
  }
  const int event = static_cast<int>(result.event);
  if (result.event == serve::GuardEvent::kNone || policy == nullptr ||
      !throttle(last_warning_[event], 1.0)) {
    return;
  }
  const char* safe = serve::safe_action_mode_name(params_.safety.safe_action);
  const unsigned long count = static_cast<unsigned long>(core_.counters().count(result.event));
  switch (result.event) {
    case serve::GuardEvent::kNonFiniteObservation:
      ROS_WARN(
          "adr policy server: dropped the observation stamped %.4f: NaN or Inf values; "
          "published the safe action (%s) instead (%lu so far)",
          stamp.toSec(), safe, count);
      break;
    case serve::GuardEvent::kWrongLength:
      ROS_WARN(
          "adr policy server: dropped the observation stamped %.4f: %zu values, the model "
          "expects %d; published the safe action (%s) instead (%lu so far)",
          stamp.toSec(), size, policy->observation_dim(), safe, count);
      break;
    case serve::GuardEvent::kStale:
      ROS_WARN(
          "adr policy server: no valid observation for more than %.3f s (~stale_timeout); "
          "publishing the safe action (%s) until fresh input returns (%lu so far)",
          params_.safety.stale_timeout, safe, count);
      break;
    case serve::GuardEvent::kIncompleteObservation:
      ROS_WARN(
          "adr policy server: could not compose the observation stamped %.4f (a data-spec "
          "source has no message within max_slop); published the safe action (%s) (%lu so far)",
          stamp.toSec(), safe, count);
      break;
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
  } else if (core_.out_of_distribution()) {
    status.summary(DiagnosticStatus::WARN, "state out of distribution");
  } else {
    status.summary(DiagnosticStatus::OK, "serving");
  }
  {
    std::lock_guard<std::mutex> info(info_mutex_);
    status.add("last load", last_load_message_);
    status.add("loads ok", loads_ok_);
    status.add("loads failed", loads_failed_);
  }
  status.add("observations from", input_ ? input_->describe() : std::string());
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
  if (policy != nullptr && policy->ood) {
    status.add("ood log density", core_.last_ood_log_density());
    status.add("ood state support", core_.last_state_support());
    status.add("ood threshold", policy->ood_threshold);
    status.add("ood threshold source",
               policy->ood_threshold_calibrated ? "calibrated from the model" : "~ood_threshold");
    status.add("ood out of distribution", core_.out_of_distribution());
    status.add("ood evaluations", counters.ood_evaluations);
    status.add("ood steps flagged", counters.ood_steps);
  } else {
    status.add("ood monitor", "off (no density models in the model, or ~ood_enabled false)");
  }
}

}  // namespace adr_imitation::ros_serve
