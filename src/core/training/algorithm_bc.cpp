// The behaviour-cloning baselines: plain regression of the policy on the demonstrations
// (bc_demo), on every sample (bc_all) or on the episodes of the highest returns (bc_top).
#include <algorithm>
#include <cmath>
#include <map>

#include "training_run.h"

namespace adr_imitation::core::training {
namespace {

// bc_all: TrainingAlgorithm's defaults (every sample, uniform weights)
class BcAll : public TrainingAlgorithm {};

class BcDemo : public TrainingAlgorithm {
 public:
  bool select_policy_pool(TrainingRun& run) const override {
    run.policy_pool = run.demo;
    return true;
  }
};

// the samples of the top_fraction of episodes by return (at least one episode; ties keep
// their order)
class BcTop : public TrainingAlgorithm {
 public:
  bool select_policy_pool(TrainingRun& run) const override {
    const Dataset& dataset = run.dataset;
    if (!dataset.has_rewards()) {
      return run.fail(TrainingStatus::kInvalidData,
                      "invalid dataset:\n  bc_top ranks episodes by return and the dataset has "
                      "no rewards");
    }
    auto returns = episode_returns(dataset);
    std::stable_sort(returns.begin(), returns.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    const std::size_t keep = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::ceil(run.config.top_fraction * returns.size())));
    std::map<std::int64_t, bool> kept;
    for (std::size_t k = 0; k < keep; ++k)
      kept[returns[k].first] = true;
    for (std::int64_t i = 0; i < dataset.size(); ++i) {
      if (kept.count(dataset.episode_ids[i]))
        run.policy_pool.push_back(i);
    }
    return true;
  }
};

}  // namespace

const TrainingAlgorithm& bc_demo_algorithm() {
  static const BcDemo algorithm{};
  return algorithm;
}

const TrainingAlgorithm& bc_all_algorithm() {
  static const BcAll algorithm{};
  return algorithm;
}

const TrainingAlgorithm& bc_top_algorithm() {
  static const BcTop algorithm{};
  return algorithm;
}

}  // namespace adr_imitation::core::training
