// Shared by the benchmarks: a monotonic clock in seconds, percentiles, a model of given
// network sizes (a few training steps: latency does not depend on the weights) and the
// scheduling of this process's threads (a client that plays a driver under `chrt -f`).
#pragma once

#include <dirent.h>
#include <sched.h>
#include <sys/types.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "adr_imitation/core/synthetic.h"

namespace adr_imitation::bench {

inline double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// The q-quantile (0..1) of `values` (0 when empty).
inline double percentile(std::vector<double> values, double q) {
  if (values.empty())
    return 0.0;
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(values.size() - 1) + 0.5);
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[static_cast<std::size_t>(k)];
}

/// The ids of this process's threads now (/proc/self/task).
inline std::vector<pid_t> thread_ids() {
  std::vector<pid_t> ids;
  DIR* tasks = opendir("/proc/self/task");
  if (tasks == nullptr)
    return ids;
  while (const dirent* entry = readdir(tasks)) {
    if (entry->d_name[0] != '.')
      ids.push_back(static_cast<pid_t>(std::atoi(entry->d_name)));
  }
  closedir(tasks);
  return ids;
}

/// Puts the threads `ids` in SCHED_FIFO at `priority`, or back in SCHED_OTHER with 0, as
/// `chrt -f -a -p` does for a whole process; false when one was refused.
inline bool set_thread_scheduling(const std::vector<pid_t>& ids, int priority) {
  sched_param param{};
  param.sched_priority = priority;
  bool ok = true;
  for (const pid_t id : ids)
    ok = sched_setscheduler(id, priority > 0 ? SCHED_FIFO : SCHED_OTHER, &param) == 0 && ok;
  return ok;
}

/// core::train_sized_synthetic_model(), or exit with a message when training fails.
inline core::Model train_sized_model(int state_dim, int action_dim,
                                     const std::vector<int>& vae_hidden,
                                     const std::vector<int>& policy_hidden, int steps) {
  core::TrainingResult result =
      core::train_sized_synthetic_model(state_dim, action_dim, vae_hidden, policy_hidden, steps);
  if (!result.ok()) {
    std::printf("training failed: %s\n", result.message.c_str());
    std::exit(1);
  }
  return std::move(result.model);
}

}  // namespace adr_imitation::bench
