#include "adr_imitation/sim/rollout.h"

#include <cmath>
#include <cstdio>

namespace adr_imitation::sim {

namespace {
// Adapts a Policy to the Behaviour interface.
class PolicyBehaviour : public Behaviour {
 public:
  explicit PolicyBehaviour(const Policy& policy) : policy_(policy) {}
  const std::string& name() const override { return name_; }
  void reset(std::uint64_t) override {}
  void act(const Environment&, const Eigen::VectorXd& observation,
           Eigen::VectorXd& action) override {
    policy_(observation, action);
  }

 private:
  const Policy& policy_;
  std::string name_ = "policy";
};
}  // namespace

EpisodeSummary run_episode(Environment& env, Behaviour& behaviour, std::uint64_t seed,
                           const StepObserver& observer) {
  env.reset(seed);
  behaviour.reset(seed);
  Eigen::VectorXd action(env.action_dim());
  Eigen::VectorXd observation = env.observation();
  action.setZero();
  env.ctrl_to_action(
      Eigen::VectorXd::Zero(env.action_dim()).cwiseMax(env.ctrl_low()).cwiseMin(env.ctrl_high()),
      action);
  EpisodeSummary summary;
  summary.seed = seed;
  summary.behaviour = behaviour.name();
  while (!env.done()) {
    behaviour.act(env, observation, action);
    const StepResult& result = env.step(action);
    if (observer)
      observer(env, observation, action, result);
    observation = result.observation;
  }
  summary.episode_return = env.episode_return();
  summary.normalized_score = env.normalized_score(summary.episode_return);
  summary.length = env.episode_step();
  summary.reason = env.last_result().reason;
  summary.rejected_actions = env.rejected_actions();
  return summary;
}

EpisodeSummary run_episode(Environment& env, const Policy& policy, std::uint64_t seed,
                           const StepObserver& observer) {
  PolicyBehaviour behaviour(policy);
  return run_episode(env, behaviour, seed, observer);
}

void summarize(EvaluationSummary& summary) {
  const double n = static_cast<double>(summary.episodes.size());
  double sum_r = 0, sum_r2 = 0, sum_s = 0, sum_s2 = 0;
  for (const auto& episode : summary.episodes) {
    sum_r += episode.episode_return;
    sum_r2 += episode.episode_return * episode.episode_return;
    sum_s += episode.normalized_score;
    sum_s2 += episode.normalized_score * episode.normalized_score;
  }
  if (n == 0)
    return;
  summary.mean_return = sum_r / n;
  summary.std_return =
      std::sqrt(std::max(0.0, sum_r2 / n - summary.mean_return * summary.mean_return));
  summary.mean_score = sum_s / n;
  summary.std_score =
      std::sqrt(std::max(0.0, sum_s2 / n - summary.mean_score * summary.mean_score));
}

EvaluationSummary evaluate(Environment& env, Behaviour& behaviour, int episodes,
                           std::uint64_t first_seed, const StepObserver& observer) {
  EvaluationSummary summary;
  for (int i = 0; i < episodes; ++i) {
    summary.episodes.push_back(run_episode(env, behaviour, first_seed + i, observer));
  }
  summarize(summary);
  return summary;
}

EvaluationSummary evaluate(Environment& env, const Policy& policy, int episodes,
                           std::uint64_t first_seed, const StepObserver& observer) {
  PolicyBehaviour behaviour(policy);
  return evaluate(env, behaviour, episodes, first_seed, observer);
}

std::string format_summary(const EvaluationSummary& summary, const std::string& task,
                           const std::string& behaviour) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof(line), "task %s, behaviour %s, %zu episodes\n", task.c_str(),
                behaviour.c_str(), summary.episodes.size());
  out += line;
  std::snprintf(line, sizeof(line), "%8s  %-22s %6s  %-14s %12s %9s %8s\n", "seed", "behaviour",
                "length", "reason", "return", "score", "rejected");
  out += line;
  for (const auto& e : summary.episodes) {
    std::snprintf(line, sizeof(line), "%8llu  %-22s %6d  %-14s %12.3f %9.2f %8d\n",
                  static_cast<unsigned long long>(e.seed), e.behaviour.c_str(), e.length,
                  termination_reason_name(e.reason), e.episode_return, e.normalized_score,
                  e.rejected_actions);
    out += line;
  }
  std::snprintf(line, sizeof(line), "mean return %.3f +- %.3f, normalised score %.2f +- %.2f\n",
                summary.mean_return, summary.std_return, summary.mean_score, summary.std_score);
  out += line;
  return out;
}

}  // namespace adr_imitation::sim
