#include "adr_imitation/serve/safety.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace adr_imitation::serve {

const char* safe_action_mode_name(SafeActionMode mode) {
  switch (mode) {
    case SafeActionMode::kHoldLast:
      return "hold_last";
    case SafeActionMode::kZero:
      return "zero";
    case SafeActionMode::kFixed:
      return "fixed";
  }
  return "unknown";
}

bool parse_safe_action_mode(const std::string& name, SafeActionMode* mode) {
  for (SafeActionMode candidate :
       {SafeActionMode::kHoldLast, SafeActionMode::kZero, SafeActionMode::kFixed}) {
    if (name == safe_action_mode_name(candidate)) {
      *mode = candidate;
      return true;
    }
  }
  return false;
}

const char* guard_event_name(GuardEvent event) {
  switch (event) {
    case GuardEvent::kNone:
      return "none";
    case GuardEvent::kNonFiniteObservation:
      return "non_finite_observation";
    case GuardEvent::kWrongLength:
      return "wrong_length";
    case GuardEvent::kStale:
      return "stale";
    case GuardEvent::kNonFiniteAction:
      return "non_finite_action";
    case GuardEvent::kOutOfDistribution:
      return "out_of_distribution";
    case GuardEvent::kIncompleteObservation:
      return "incomplete_observation";
    case GuardEvent::kCount:
      break;
  }
  return "unknown";
}

std::string SafetyConfig::check() const {
  if (!(stale_timeout >= 0.0) || std::isinf(stale_timeout))
    return "stale_timeout must be a finite number of seconds >= 0 (0 disables the watchdog)";
  if (!(max_action_change >= 0.0) || std::isinf(max_action_change))
    return "max_action_change must be finite and >= 0 (0 disables)";
  if (safe_action == SafeActionMode::kFixed && fixed_action.empty())
    return "safe_action 'fixed' needs safe_action_values (one value per action dimension)";
  for (double value : fixed_action) {
    if (!std::isfinite(value))
      return "safe_action_values must be finite";
  }
  for (double value : max_change) {
    if (!(value >= 0.0) || std::isinf(value))
      return "max_action_change_per_dimension values must be finite and >= 0 (0 disables)";
  }
  for (const auto* list : {&action_min, &action_max}) {
    for (double value : *list) {
      if (std::isnan(value))
        return "action_min / action_max must not contain NaN";
    }
  }
  if (ood_samples < 1)
    return "ood_samples must be >= 1";
  if (ood_every < 1)
    return "ood_every must be >= 1";
  if (!(ood_max_rate >= 0.0) || std::isinf(ood_max_rate))
    return "ood_max_rate must be finite and >= 0 (0 = no limit)";
  if (!(ood_margin >= 0.0) || std::isinf(ood_margin))
    return "ood_margin must be finite and >= 0";
  if (!(ood_max_state_support >= 0.0) || std::isinf(ood_max_state_support))
    return "ood_max_state_support must be finite and >= 0";
  if (std::isinf(ood_threshold))
    return "ood_threshold must be finite (or unset for the calibrated default)";
  return {};
}

namespace {

// one value for every dimension, or one per dimension
bool expand(const std::vector<double>& values, int dim, double fallback_unused,
            Eigen::VectorXd* out) {
  if (values.size() == 1) {
    out->setConstant(dim, values[0]);
    return true;
  }
  if (static_cast<int>(values.size()) != dim)
    return false;
  *out = Eigen::Map<const Eigen::VectorXd>(values.data(), dim);
  return true;
}

}  // namespace

std::string resolve_limits(const core::Model& model, const SafetyConfig& config,
                           ActionLimits* limits) {
  const int dim = model.action_dim;
  const double inf = std::numeric_limits<double>::infinity();
  limits->lower.setConstant(dim, -inf);
  limits->upper.setConstant(dim, inf);
  limits->max_change.setZero(dim);
  if (config.clamp) {
    // the model's limits: the action range of its training data
    const auto& summary = model.dataset_summary;
    if (summary.action_min.size() == dim && summary.action_max.size() == dim) {
      limits->lower = summary.action_min;
      limits->upper = summary.action_max;
    }
    std::ostringstream error;
    if (!config.action_min.empty() && !expand(config.action_min, dim, -inf, &limits->lower)) {
      error << "action_min has " << config.action_min.size() << " values; the model's action has "
            << dim << " dimensions (give 1 or " << dim << ")";
      return error.str();
    }
    if (!config.action_max.empty() && !expand(config.action_max, dim, inf, &limits->upper)) {
      error << "action_max has " << config.action_max.size() << " values; the model's action has "
            << dim << " dimensions (give 1 or " << dim << ")";
      return error.str();
    }
    for (int i = 0; i < dim; ++i) {
      if (!(limits->lower(i) <= limits->upper(i))) {
        error << "action limit " << i << ": min " << limits->lower(i) << " > max "
              << limits->upper(i);
        return error.str();
      }
    }
  }
  if (!config.max_change.empty() && !expand(config.max_change, dim, 0.0, &limits->max_change)) {
    std::ostringstream error;
    error << "max_action_change_per_dimension has " << config.max_change.size()
          << " values; the model's action has " << dim << " dimensions (give 1 or " << dim << ")";
    return error.str();
  }
  if (config.max_action_change > 0.0) {
    for (int i = 0; i < dim; ++i) {
      double& step = limits->max_change(i);
      step = step > 0.0 ? std::min(step, config.max_action_change) : config.max_action_change;
    }
  }
  return {};
}

bool clamp_action(const ActionLimits& limits, double* action) noexcept {
  bool changed = false;
  const Eigen::Index dim = limits.lower.size();
  for (Eigen::Index i = 0; i < dim; ++i) {
    const double value = std::min(std::max(action[i], limits.lower(i)), limits.upper(i));
    changed |= value != action[i];
    action[i] = value;
  }
  return changed;
}

bool rate_limit_action(const ActionLimits& limits, const double* previous,
                       double* action) noexcept {
  bool changed = false;
  const Eigen::Index dim = limits.max_change.size();
  for (Eigen::Index i = 0; i < dim; ++i) {
    const double step = limits.max_change(i);
    if (step <= 0.0)
      continue;
    const double value = std::min(std::max(action[i], previous[i] - step), previous[i] + step);
    changed |= value != action[i];
    action[i] = value;
  }
  return changed;
}

bool all_finite(const double* values, std::size_t size) noexcept {
  for (std::size_t i = 0; i < size; ++i) {
    if (!std::isfinite(values[i]))
      return false;
  }
  return true;
}

}  // namespace adr_imitation::serve
