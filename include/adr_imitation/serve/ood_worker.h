// The OOD monitor off the control thread: a worker thread at the lowest CPU priority (nice 19)
// scores the policy's actions with its own copy of the monitor, at its own rate. The control
// thread hands over the newest (observation, action) without blocking: when the worker is
// still busy, the newest submission replaces the one waiting (latest wins), so the score
// never delays an action and never falls behind by more than one step.
//
//   OodWorker worker([&](const OodWorker::Score& s) { publish(s); });   // callback: worker
//   worker.submit(policy, observation, action, stamp_seconds);          // control thread
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include <Eigen/Core>

#include "adr_imitation/serve/ood_monitor.h"
#include "adr_imitation/serve/serving_core.h"

namespace adr_imitation::serve {

class OodWorker {
 public:
  /// One scored step.
  struct Score {
    OodEvaluation ood;
    double threshold = 0.0;
    double stamp = 0.0;        ///< the submitted observation's time (seconds)
    double max_support = 0.0;  ///< the policy's ood_max_state_support
  };
  using Callback = std::function<void(const Score&)>;

  /// Starts the worker thread; `callback` runs on it after each evaluation. `nice` is the
  /// worker's nice value (19 = runs only on what the other threads leave).
  explicit OodWorker(Callback callback, int nice = 19);
  ~OodWorker();
  OodWorker(const OodWorker&) = delete;
  OodWorker& operator=(const OodWorker&) = delete;

  /// Control thread: offers `policy`'s step for scoring. Never blocks (a busy hand-over slot
  /// skips the step) and never allocates. False when skipped or the policy has no background
  /// monitor.
  bool submit(const ServedPolicy& policy, const double* observation, const double* action,
              double stamp) noexcept;

  std::uint64_t evaluations() const { return evaluations_.load(std::memory_order_relaxed); }
  std::uint64_t flagged() const { return flagged_.load(std::memory_order_relaxed); }
  /// Steps not scored: replaced before the worker took them, or offered while it was taking
  /// one (the monitor's rate fell behind the observations').
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  /// The newest verdict (false before the first).
  bool out_of_distribution() const { return out_of_distribution_.load(std::memory_order_relaxed); }
  double last_log_density() const { return last_log_density_.load(std::memory_order_relaxed); }
  double last_state_support() const { return last_state_support_.load(std::memory_order_relaxed); }

 private:
  void run(int nice);

  Callback callback_;
  std::mutex mutex_;  // guards the hand-over slot below (held for a copy only)
  std::condition_variable wake_;
  bool pending_ = false, stop_ = false;
  std::shared_ptr<OodMonitor> pending_monitor_;
  Eigen::VectorXd pending_observation_, pending_action_;
  double pending_threshold_ = 0.0, pending_max_support_ = 0.0, pending_stamp_ = 0.0;
  std::atomic<std::uint64_t> evaluations_{0}, flagged_{0}, dropped_{0};
  std::atomic<bool> out_of_distribution_{false};
  std::atomic<double> last_log_density_{0.0}, last_state_support_{0.0};
  std::thread thread_;
};

}  // namespace adr_imitation::serve
