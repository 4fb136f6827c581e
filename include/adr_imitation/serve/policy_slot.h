// A loaded, validated policy ready for the control path, how it is built from a model file
// (off the control path), and the lock-free slot that hands it to the control path.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "adr_imitation/core/model.h"
#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/serve/ood_monitor.h"
#include "adr_imitation/serve/safety.h"

namespace adr_imitation::serve {

/// Everything the control path needs for one model. Built by load_served_policy() on a
/// loader thread; afterwards only the control path touches it (act / OOD buffers).
struct ServedPolicy {
  ServedPolicy(const core::Model& loaded, std::string file_path, std::uint32_t file_checksum);

  core::Model model;
  SafetyConfig config;  ///< the settings it was built with (guards, limits, OOD)
  /// True when it only re-applies new settings to the running model (dynamic reconfigure).
  bool settings_update = false;
  std::string path;
  std::uint32_t checksum = 0;  ///< CRC-32 of the whole file (identity of the model)
  core::PolicyRuntime runtime;
  ActionLimits limits;
  Eigen::VectorXd fixed_action;     ///< SafeActionMode::kFixed
  std::unique_ptr<OodMonitor> ood;  ///< null without density models or when disabled
  /// A second monitor for OodWorker (its buffers are the worker's); shared so that it outlives
  /// a swap while the worker scores with it. Null when `ood` is.
  std::shared_ptr<OodMonitor> background_ood;
  double ood_threshold = 0.0;  ///< NaN: OOD scores are published, never flagged
  bool ood_threshold_calibrated = false;

  /// Control-path buffers, sized by the loader so that adopting the policy allocates nothing.
  Eigen::VectorXd action, raw_action, last_action, newest_observation;
  /// The observation and raw action of the step whose OOD score is still due.
  Eigen::VectorXd ood_observation, ood_action;

  int observation_dim() const { return runtime.observation_dim(); }
  int action_dim() const { return runtime.action_dim(); }
  /// "model.bin (crc 1a2b3c4d): adr, 11 -> 3, 2000 samples (100 demonstrations)".
  std::string summary() const;
};

/// What a replacement model must agree with: the dimensions (0 = anything) and a check of the
/// data spec against the subscriptions (empty string = compatible).
struct LoadExpectation {
  int observation_dim = 0;
  int action_dim = 0;
  std::function<std::string(const core::Model&)> check_data_spec;
};

struct LoadResult {
  bool ok = false;
  std::string message;  ///< why it failed, or a summary of what was loaded
  std::unique_ptr<ServedPolicy> policy;
};

/// Reads, validates (checksum, version, consistency, dimensions, data spec, limits overrides)
/// and prepares a model file for serving. Never throws; failures come back as a message.
LoadResult load_served_policy(const std::string& path, const SafetyConfig& config,
                              const LoadExpectation& expectation);

/// The same from an in-memory model (`path` names it in messages).
LoadResult make_served_policy(const core::Model& model, const std::string& path,
                              std::uint32_t checksum, const SafetyConfig& config,
                              const LoadExpectation& expectation);

/// Hands policies from loader threads to the control path without locks: publish() stores a
/// pending policy (replacing a pending one nobody took yet); the control path calls take()
/// each step, which is one atomic exchange and never blocks. The control path returns the
/// policy it stops using with retire(); it is freed by the next publish() (or the slot's
/// destructor), so the control path never frees memory either.
class PolicySlot {
 public:
  PolicySlot() = default;
  PolicySlot(const PolicySlot&) = delete;
  PolicySlot& operator=(const PolicySlot&) = delete;
  ~PolicySlot();

  /// Loader side (any thread; one publisher at a time).
  void publish(std::unique_ptr<ServedPolicy> policy);
  /// Number of publish() calls so far.
  std::uint64_t published() const { return published_.load(std::memory_order_acquire); }

  /// Control side: the pending policy, or null. The caller owns it.
  ServedPolicy* take() noexcept { return pending_.exchange(nullptr, std::memory_order_acq_rel); }
  /// Control side: hands back a policy no longer used (may be null).
  void retire(ServedPolicy* policy) noexcept;

 private:
  std::atomic<ServedPolicy*> pending_{nullptr};
  std::atomic<ServedPolicy*> retired_{nullptr};
  std::atomic<std::uint64_t> published_{0};
};

}  // namespace adr_imitation::serve
