// Rollout and evaluation helpers: run seeded episodes of a Behaviour or of any policy function
// and collect returns and normalised scores. Used by the collection CLI, the tests, and by the
// learning side to evaluate trained policies in-process.
//
//   auto loaded = Environment::load(builtin_task_path("pendulum"));
//   Policy policy = [&](const Eigen::VectorXd& obs, Eigen::VectorXd& action) { ... };
//   EvaluationSummary s = evaluate(*loaded.env, policy, 10, 1000);  // seeds 1000..1009
//   std::cout << format_summary(s, loaded.env->task_name(), "policy");
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "adr_imitation/sim/behaviour.h"
#include "adr_imitation/sim/environment.h"

namespace adr_imitation::sim {

// A policy: writes the action for `observation` into `action`. `action` arrives sized
// env.action_dim() and holding the previous action (zero-ctrl action at the episode start);
// it is in the env's action convention ([-1, 1] per actuator for normalized tasks). A NaN or a
// resized action is rejected by the env (previous action held, counted in rejected_actions).
using Policy = std::function<void(const Eigen::VectorXd& observation, Eigen::VectorXd& action)>;

// Called after every control step: the observation the action answered, the action given, and
// the step's result (result.observation is the new observation).
using StepObserver = std::function<void(const Environment& env, const Eigen::VectorXd& observation,
                                        const Eigen::VectorXd& action, const StepResult& result)>;

struct EpisodeSummary {
  std::uint64_t seed = 0;
  double episode_return = 0.0;
  double normalized_score = 0.0;  // NaN when the task has no reference returns
  int length = 0;                 // control steps
  TerminationReason reason = TerminationReason::kNone;
  int rejected_actions = 0;
  std::string behaviour;  // Behaviour::name() after reset ("policy" for a Policy)
};

struct EvaluationSummary {
  std::vector<EpisodeSummary> episodes;
  double mean_return = 0.0, std_return = 0.0;  // population standard deviation
  double mean_score = 0.0, std_score = 0.0;    // NaN without reference returns
};

// One episode: env.reset(seed), behaviour.reset(seed), then act/step until done.
EpisodeSummary run_episode(Environment& env, Behaviour& behaviour, std::uint64_t seed,
                           const StepObserver& observer = {});
EpisodeSummary run_episode(Environment& env, const Policy& policy, std::uint64_t seed,
                           const StepObserver& observer = {});

// `episodes` episodes with seeds first_seed, first_seed + 1, ...
EvaluationSummary evaluate(Environment& env, Behaviour& behaviour, int episodes,
                           std::uint64_t first_seed, const StepObserver& observer = {});
EvaluationSummary evaluate(Environment& env, const Policy& policy, int episodes,
                           std::uint64_t first_seed, const StepObserver& observer = {});

// Mean/std over the episodes (fills the summary's statistics from its episodes).
void summarize(EvaluationSummary& summary);

// A plain-text table: one row per episode (seed, behaviour, length, reason, return, score,
// rejected) and a mean +- std row.
std::string format_summary(const EvaluationSummary& summary, const std::string& task,
                           const std::string& behaviour);

}  // namespace adr_imitation::sim
