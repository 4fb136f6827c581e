#include "adr_imitation/ros/policy_server_params.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "adr_imitation/ros/parameter_reader.h"

namespace adr_imitation::ros_serve {

std::string check_live_limits(const serve::SafetyConfig& safety, bool ood_threshold_calibrated) {
  std::string error = ros_params::at_least_error("stale_timeout", safety.stale_timeout, 0.0, false,
                                                 " s (0 = no watchdog)");
  if (error.empty()) {
    error = ros_params::at_least_error("max_action_change", safety.max_action_change, 0.0, false,
                                       " (0 = off)");
  }
  const double threshold = safety.ood_threshold;
  if (error.empty() &&
      (std::isinf(threshold) || (!ood_threshold_calibrated && std::isnan(threshold)))) {
    error = "~ood_threshold must be finite (or ~ood_threshold_calibrated true), got " +
            std::string(std::isnan(threshold) ? "nan"
                        : threshold > 0       ? "inf"
                                              : "-inf");
  }
  return error;
}

std::string describe_limits(const serve::SafetyConfig& c) {
  char text[256];
  std::snprintf(
      text, sizeof(text),
      "max_action_change %g, stale_timeout %g s, clamp %s, ood_threshold %s, "
      "ood_safe_action %s",
      c.max_action_change, c.stale_timeout, c.clamp ? "on" : "off",
      std::isfinite(c.ood_threshold) ? std::to_string(c.ood_threshold).c_str() : "calibrated",
      c.ood_safe_action ? "on" : "off");
  return text;
}

ParamsReport read_params(const ros::NodeHandle& private_node, PolicyServerParams* params) {
  PolicyServerParams& out = *params;
  ros_params::ParameterReader p(private_node);
  ParamsReport report;

  p.get("model_path", &out.model_path);
  std::string mode = "every_observation";
  p.get("mode", &mode);
  if (mode == "every_observation") {
    out.mode = ServeMode::kEveryObservation;
  } else if (mode == "fixed_rate") {
    out.mode = ServeMode::kFixedRate;
  } else {
    p.fail("~mode must be 'every_observation' or 'fixed_rate', got '" + mode + "'");
  }
  p.get("rate", &out.rate);
  if (out.mode == ServeMode::kFixedRate)
    p.require_at_least("rate", out.rate, 0.0, true, " Hz in fixed_rate mode");
  p.get("watchdog_rate", &out.watchdog_rate);
  p.require_at_least("watchdog_rate", out.watchdog_rate, 0.0, false, " Hz (0 = no watchdog)");
  p.get("observation_input", &out.observation_input);
  if (p.ok() && out.observation_input != "auto" && out.observation_input != "observation_message" &&
      out.observation_input != "data_spec") {
    p.fail("~observation_input must be 'auto', 'observation_message' or 'data_spec', got '" +
           out.observation_input + "'");
  }
  p.get("data_spec_file", &out.data_spec_file);
  p.get("trigger_topic", &out.trigger_topic);
  p.get("source_wait", &out.source_wait);
  p.require_at_least("source_wait", out.source_wait, 0.0, false, " s (0 = never wait)");
  p.get("observation_topic", &out.observation_topic);
  p.get("action_topic", &out.action_topic);
  p.get("command_topic", &out.command_topic);
  p.get("publish_action", &out.publish_action);
  p.get("publish_command", &out.publish_command);
  p.get("model_updates_topic", &out.model_updates_topic);
  p.get("follow_model_updates", &out.follow_model_updates);
  p.get("queue_size", &out.queue_size);
  p.require_at_least("queue_size", out.queue_size, 1);
  p.get("inline_callbacks", &out.inline_callbacks);
  p.get("realtime_priority", &out.realtime_priority);
  p.require_at_least("realtime_priority", out.realtime_priority, 0, " (0 = off)");
  if (p.ok() && out.realtime_priority > 99) {
    p.fail("~realtime_priority must be <= 99 (a SCHED_FIFO priority, 0 = off), got " +
           std::to_string(out.realtime_priority));
  }
  p.get("realtime_required", &out.realtime_required);
  p.get("publish_ood", &out.publish_ood);
  p.get("diagnostic_period", &out.diagnostic_period);
  p.require_at_least("diagnostic_period", out.diagnostic_period, 0.0, false,
                     " s (0 = no periodic diagnostics)");
  p.get("time_jump_forward_threshold", &out.time_jump_forward_threshold);
  p.require_at_least("time_jump_forward_threshold", out.time_jump_forward_threshold, 0.0, false,
                     " s (0 = only backward jumps)");
  serve::InputExpectation& input = out.input;
  p.get("observation_grace_period", &input.grace_period);
  p.require_at_least("observation_grace_period", input.grace_period, 0.0, false,
                     " s (0 = never warn of a dead input)");
  p.get("expected_observation_rate", &input.expected_rate);
  p.require_at_least("expected_observation_rate", input.expected_rate, 0.0, false,
                     " Hz (0 = no rate band)");
  p.get("observation_rate_tolerance", &input.tolerance);
  p.require_at_least("observation_rate_tolerance", input.tolerance, 0.0, false);
  if (p.ok() && !(input.tolerance < 1.0)) {
    std::ostringstream text;
    text << "~observation_rate_tolerance must be < 1 (a fraction of ~expected_observation_rate), "
            "got "
         << input.tolerance;
    p.fail(text.str());
  }
  p.get("expected_action_rate", &out.expected_action_rate);
  p.require_at_least("expected_action_rate", out.expected_action_rate, 0.0, false,
                     " Hz (0 = no rate band)");
  p.get("action_rate_tolerance", &out.action_rate_tolerance);
  p.require_at_least("action_rate_tolerance", out.action_rate_tolerance, 0.0, false);
  if (p.ok() && !(out.action_rate_tolerance < 1.0)) {
    std::ostringstream text;
    text << "~action_rate_tolerance must be < 1 (a fraction of ~expected_action_rate), got "
         << out.action_rate_tolerance;
    p.fail(text.str());
  }

  serve::SafetyConfig& safety = out.safety;
  p.get("stale_timeout", &safety.stale_timeout);
  std::string safe_action = serve::safe_action_mode_name(safety.safe_action);
  p.get("safe_action", &safe_action);
  if (p.ok() && !serve::parse_safe_action_mode(safe_action, &safety.safe_action))
    p.fail("~safe_action must be 'hold_last', 'zero' or 'fixed', got '" + safe_action + "'");
  p.get_list("safe_action_values", &safety.fixed_action);
  p.get_list("action_min", &safety.action_min);
  p.get_list("action_max", &safety.action_max);
  // one limit for every value (live-tunable) and an optional one per value
  {
    XmlRpc::XmlRpcValue raw;
    if (private_node.getParam("max_action_change", raw) &&
        raw.getType() == XmlRpc::XmlRpcValue::TypeArray) {
      p.fail(
          "~max_action_change must be one number (the limit for every action value, tunable "
          "with dynamic_reconfigure); give per-dimension limits as "
          "~max_action_change_per_dimension");
    }
  }
  p.get("max_action_change", &safety.max_action_change);
  p.get_list("max_action_change_per_dimension", &safety.max_change);
  p.get("clamp", &safety.clamp);
  p.get("ood_enabled", &safety.ood_enabled);
  p.get("ood_threshold", &safety.ood_threshold);
  bool calibrated = !std::isfinite(safety.ood_threshold);
  if (p.get("ood_threshold_calibrated", &calibrated) && calibrated)
    safety.ood_threshold = std::numeric_limits<double>::quiet_NaN();
  if (p.ok() && !calibrated && std::isnan(safety.ood_threshold))
    p.fail("~ood_threshold_calibrated is false but ~ood_threshold is not set");
  // the live-tunable limits: the rules dynamic_reconfigure applies too
  if (p.ok()) {
    if (const std::string error = check_live_limits(safety, calibrated); !error.empty())
      p.fail(error);
  }
  p.get("ood_margin", &safety.ood_margin);
  p.get("ood_max_state_support", &safety.ood_max_state_support);
  p.get("ood_samples", &safety.ood_samples);
  p.get("ood_every", &safety.ood_every);
  p.get("ood_max_rate", &safety.ood_max_rate);
  p.require_at_least("ood_max_rate", safety.ood_max_rate, 0.0, false, " Hz (0 = no limit)");
  p.get("ood_safe_action", &safety.ood_safe_action);
  int seed = static_cast<int>(safety.ood_seed);
  p.get("ood_seed", &seed);
  p.require_at_least("ood_seed", seed, 0);
  safety.ood_seed = static_cast<std::uint64_t>(seed);
  if (p.ok()) {
    if (const std::string check = safety.check(); !check.empty())
      p.fail("~" + check);
  }
  report.error = p.error();
  if (report.error.empty())
    report.unknown = p.unknown_reports();
  return report;
}

}  // namespace adr_imitation::ros_serve
