#include "adr_imitation/serve/ood_worker.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace adr_imitation::serve {

OodWorker::OodWorker(Callback callback, int nice) : callback_(std::move(callback)) {
  thread_ = std::thread([this, nice] { run(nice); });
}

OodWorker::~OodWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

bool OodWorker::submit(const ServedPolicy& policy, const double* observation, const double* action,
                       double stamp) noexcept {
  if (!policy.background_ood)
    return false;
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;  // the worker is taking the previous step: skip this one
  }
  // sized once per model dimensions (the assignment allocates only when they change)
  pending_observation_ = Eigen::Map<const Eigen::VectorXd>(observation, policy.observation_dim());
  pending_action_ = Eigen::Map<const Eigen::VectorXd>(action, policy.action_dim());
  if (pending_)
    dropped_.fetch_add(1, std::memory_order_relaxed);  // the waiting step is replaced
  pending_monitor_ = policy.background_ood;            // a reference count, no allocation
  pending_threshold_ = policy.ood_threshold;
  pending_max_support_ = policy.config.ood_max_state_support;
  pending_stamp_ = stamp;
  pending_ = true;
  lock.unlock();
  wake_.notify_one();
  return true;
}

void OodWorker::run(int nice) {
  // the lowest priority: the control path and everything else on the machine come first
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), nice);
  Eigen::VectorXd observation, action;
  std::shared_ptr<OodMonitor> monitor;
  Score score;
  for (;;) {
    double threshold = 0.0, max_support = 0.0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return pending_ || stop_; });
      if (stop_)
        return;
      observation = pending_observation_;
      action = pending_action_;
      // taken, not copied: the control thread then never drops the last reference (a free)
      monitor = std::move(pending_monitor_);
      threshold = pending_threshold_;
      max_support = pending_max_support_;
      score.stamp = pending_stamp_;
      pending_ = false;
    }
    score.ood = monitor->evaluate(observation.data(), action.data(), threshold, max_support);
    const OodEvaluation& ood = score.ood;
    score.threshold = threshold;
    score.max_support = max_support;
    last_log_density_.store(ood.log_density, std::memory_order_relaxed);
    last_state_support_.store(ood.state_support, std::memory_order_relaxed);
    out_of_distribution_.store(ood.out_of_distribution, std::memory_order_relaxed);
    if (ood.out_of_distribution)
      flagged_.fetch_add(1, std::memory_order_relaxed);
    evaluations_.fetch_add(1, std::memory_order_relaxed);
    if (callback_)
      callback_(score);
  }
}

}  // namespace adr_imitation::serve
