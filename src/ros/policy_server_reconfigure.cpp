// PolicyServerNode's dynamic_reconfigure side: the server of the live-tunable limits and the
// callback that checks a change with the start-up rules (check_live_limits()) and hands the
// running model, rebuilt with the new limits, to the control path. Runs on the loader thread.
#include <cmath>
#include <limits>

#include "adr_imitation/ros/policy_server.h"

namespace adr_imitation::ros_serve {

void PolicyServerNode::start_reconfigure_server() {
  ros::NodeHandle loader_private(private_node_);
  loader_private.setCallbackQueue(&loader_queue_);
  reconfigure_ = std::make_unique<dynamic_reconfigure::Server<adr_imitation::PolicyServerConfig>>(
      reconfigure_mutex_, loader_private);
  // show the start-up values (already validated and applied), then listen for changes
  const serve::SafetyConfig& safety = params_.safety;
  reconfigure_state_ = adr_imitation::PolicyServerConfig::__getDefault__();
  reconfigure_state_.max_action_change = safety.max_action_change;
  reconfigure_state_.stale_timeout = safety.stale_timeout;
  reconfigure_state_.clamp = safety.clamp;
  reconfigure_state_.ood_threshold_calibrated = !std::isfinite(safety.ood_threshold);
  reconfigure_state_.ood_threshold =
      std::isfinite(safety.ood_threshold) ? safety.ood_threshold : 0.0;
  reconfigure_state_.ood_safe_action = safety.ood_safe_action;
  adr_imitation::PolicyServerConfig shown = reconfigure_state_;
  reconfigure_->updateConfig(shown);
  reconfigure_->setCallback([this](adr_imitation::PolicyServerConfig& config, std::uint32_t level) {
    on_reconfigure(config, level);
  });
}

void PolicyServerNode::on_reconfigure(adr_imitation::PolicyServerConfig& config,
                                      std::uint32_t /*level*/) {
  std::lock_guard<std::mutex> lock(load_mutex_);
  const adr_imitation::PolicyServerConfig& was = reconfigure_state_;
  serve::SafetyConfig next = live_safety_;
  // only what changed: a per-dimension rate limit or an unchanged value stays as it is
  if (config.max_action_change != was.max_action_change)
    next.max_action_change = config.max_action_change;
  if (config.stale_timeout != was.stale_timeout)
    next.stale_timeout = config.stale_timeout;
  if (config.clamp != was.clamp)
    next.clamp = config.clamp;
  if (config.ood_threshold_calibrated != was.ood_threshold_calibrated ||
      config.ood_threshold != was.ood_threshold) {
    next.ood_threshold = config.ood_threshold_calibrated ? std::numeric_limits<double>::quiet_NaN()
                                                         : config.ood_threshold;
  }
  if (config.ood_safe_action != was.ood_safe_action)
    next.ood_safe_action = config.ood_safe_action;
  // the start-up rules first (a NaN ood_threshold without ood_threshold_calibrated would
  // otherwise look like the calibrated one, "unchanged"), then the serving core's own check
  std::string refusal = check_live_limits(next, config.ood_threshold_calibrated);
  const serve::SafetyConfig& now = live_safety_;
  const bool same_threshold = std::isnan(next.ood_threshold)
                                  ? std::isnan(now.ood_threshold)
                                  : next.ood_threshold == now.ood_threshold;
  if (refusal.empty() && next.max_action_change == now.max_action_change &&
      next.stale_timeout == now.stale_timeout && next.clamp == now.clamp && same_threshold &&
      next.ood_safe_action == now.ood_safe_action) {
    reconfigure_state_ = config;
    return;  // the start-up call, or nothing changed
  }
  if (refusal.empty()) {
    if (const std::string check = next.check(); !check.empty())
      refusal = "~" + check;
  }
  serve::LoadResult rebuilt;
  if (refusal.empty() && active_model_) {
    // the running model, rebuilt with the new settings on this thread; the control path adopts
    // it between two observations like a hot reload (no lock, no allocation there)
    rebuilt = serve::make_served_policy(*active_model_, active_path_, active_checksum_, next, {});
    if (!rebuilt.ok)
      refusal = rebuilt.message;
  }
  if (!refusal.empty()) {
    // the whole request is refused: the values in force stay, and the server publishes them
    // back (dynparam get, rqt_reconfigure and the parameter server show what serves)
    config = was;
    {
      std::lock_guard<std::mutex> info(info_mutex_);
      ++reconfigurations_refused_;
      last_refused_reconfiguration_ = refusal;
    }
    ROS_WARN("adr policy server: reconfiguration refused: %s; keeping %s", refusal.c_str(),
             describe_limits(live_safety_).c_str());
    return;
  }
  if (rebuilt.policy) {
    rebuilt.policy->settings_update = true;
    core_.slot().publish(std::move(rebuilt.policy));
  }
  live_safety_ = next;
  reconfigure_state_ = config;
  const std::string after = describe_limits(next);
  {
    std::lock_guard<std::mutex> info(info_mutex_);
    ++reconfigurations_;
    last_reconfigure_message_ = after;
  }
  ROS_INFO("adr policy server: reconfigured: %s", after.c_str());
}

}  // namespace adr_imitation::ros_serve
