#include "adr_imitation/serve/policy_slot.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "adr_imitation/core/model_file.h"

namespace adr_imitation::serve {

ServedPolicy::ServedPolicy(const core::Model& loaded, std::string file_path,
                           std::uint32_t file_checksum)
    : model(loaded), path(std::move(file_path)), checksum(file_checksum), runtime(loaded) {}

std::string ServedPolicy::summary() const {
  std::string algorithm = "unknown";
  for (const auto& [key, value] : model.training_config) {
    if (key == "algorithm")
      algorithm = value;
  }
  char crc[16];
  std::snprintf(crc, sizeof(crc), "%08x", checksum);
  std::ostringstream out;
  out << path << " (crc " << crc << "): " << algorithm << ", " << model.observation_dim << " -> "
      << model.action_dim << ", " << model.dataset_summary.samples << " samples ("
      << model.dataset_summary.demonstration_samples << " demonstrations), density models "
      << (model.has_density_models ? "yes" : "no");
  return out.str();
}

LoadResult make_served_policy(const core::Model& model, const std::string& path,
                              std::uint32_t checksum, const SafetyConfig& config,
                              const LoadExpectation& expectation) {
  LoadResult result;
  auto fail = [&](const std::string& why) {
    result.ok = false;
    result.message = path + ": " + why;
    result.policy.reset();
    return std::move(result);
  };
  if (const std::string error = model.check_consistency(); !error.empty())
    return fail(error);
  if (expectation.observation_dim > 0 || expectation.action_dim > 0) {
    const int obs =
        expectation.observation_dim > 0 ? expectation.observation_dim : model.observation_dim;
    const int act = expectation.action_dim > 0 ? expectation.action_dim : model.action_dim;
    if (const std::string error = model.check_dimensions(obs, act); !error.empty())
      return fail(error + " (the running server's subscriptions and publishers are fixed)");
  }
  if (expectation.check_data_spec) {
    if (const std::string error = expectation.check_data_spec(model); !error.empty())
      return fail("data spec incompatible with the server's subscriptions: " + error);
  }
  try {
    auto policy = std::make_unique<ServedPolicy>(model, path, checksum);
    policy->config = config;
    if (const std::string error = resolve_limits(model, config, &policy->limits); !error.empty())
      return fail(error);
    const int dim = model.action_dim;
    if (config.safe_action == SafeActionMode::kFixed) {
      if (static_cast<int>(config.fixed_action.size()) != dim) {
        return fail("safe_action_values has " + std::to_string(config.fixed_action.size()) +
                    " values; the model's action has " + std::to_string(dim));
      }
      policy->fixed_action = Eigen::Map<const Eigen::VectorXd>(config.fixed_action.data(), dim);
    } else {
      policy->fixed_action.setZero(dim);
    }
    policy->ood_threshold = std::numeric_limits<double>::quiet_NaN();
    if (config.ood_enabled && model.has_density_models) {
      policy->ood = std::make_unique<OodMonitor>(model, config.ood_samples, config.ood_seed);
      policy->background_ood =
          std::make_shared<OodMonitor>(model, config.ood_samples, config.ood_seed);
      if (std::isfinite(config.ood_threshold)) {
        policy->ood_threshold = config.ood_threshold;
      } else {
        policy->ood_threshold_calibrated =
            calibrated_threshold(model, config.ood_margin, &policy->ood_threshold);
      }
    }
    policy->action.setZero(dim);
    policy->raw_action.setZero(dim);
    policy->last_action.setZero(dim);
    policy->newest_observation.setZero(model.observation_dim);
    policy->ood_observation.setZero(model.observation_dim);
    policy->ood_action.setZero(dim);
    // warm up: the first evaluations size every cache, so the control path allocates nothing
    Eigen::VectorXd observation = model.normalizer.state_mean;
    policy->runtime.act(observation.data(), policy->raw_action.data());
    if (policy->ood) {
      policy->ood->log_density(observation.data(), policy->raw_action.data());
      policy->background_ood->log_density(observation.data(), policy->raw_action.data());
    }
    policy->raw_action.setZero();
    result.ok = true;
    result.policy = std::move(policy);
    result.message = result.policy->summary();
  } catch (const std::exception& error) {
    return fail(std::string("cannot prepare the model for serving: ") + error.what());
  }
  return result;
}

LoadResult load_served_policy(const std::string& path, const SafetyConfig& config,
                              const LoadExpectation& expectation) {
  LoadResult result;
  try {
    std::ifstream file(path, std::ios::binary);
    if (!file) {
      result.message = path + ": cannot open the model file";
      return result;
    }
    const std::string bytes((std::istreambuf_iterator<char>(file)),
                            std::istreambuf_iterator<char>());
    if (file.bad()) {
      result.message = path + ": read error";
      return result;
    }
    core::Model model;
    const core::FileStatus status = core::deserialize_model(bytes, path, &model);
    if (!status.ok) {
      result.message = status.message;
      return result;
    }
    return make_served_policy(model, path, core::crc32(bytes.data(), bytes.size()), config,
                              expectation);
  } catch (const std::exception& error) {
    result.message = path + ": " + error.what();
    return result;
  }
}

PolicySlot::~PolicySlot() {
  delete pending_.exchange(nullptr);
  delete retired_.exchange(nullptr);
}

void PolicySlot::publish(std::unique_ptr<ServedPolicy> policy) {
  // free what the control path handed back, then offer the new policy; a pending policy the
  // control path did not take yet is replaced (and freed here, off the control path)
  delete retired_.exchange(nullptr, std::memory_order_acq_rel);
  delete pending_.exchange(policy.release(), std::memory_order_acq_rel);
  published_.fetch_add(1, std::memory_order_acq_rel);
}

void PolicySlot::retire(ServedPolicy* policy) noexcept {
  // normally empty: publish() frees it before offering the next policy
  delete retired_.exchange(policy, std::memory_order_acq_rel);
}

}  // namespace adr_imitation::serve
