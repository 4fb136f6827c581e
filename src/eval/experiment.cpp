#include "adr_imitation/eval/experiment.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "adr_imitation/core/atomic_file.h"
#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/sim/behaviour.h"

namespace adr_imitation::eval {

namespace {
// "a, b, c"
std::string comma_list(const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& name : names)
    list += (list.empty() ? "" : ", ") + name;
  return list;
}
}  // namespace

const std::vector<std::string>& regime_names() {
  static const std::vector<std::string> names = {"medium",           "replay",
                                                 "medium_expert",    "imperfect_medium",
                                                 "imperfect_replay", "imperfect_medium_expert"};
  return names;
}

std::string regime_error(const std::string& regime) {
  const std::vector<std::string>& names = regime_names();
  if (std::find(names.begin(), names.end(), regime) != names.end())
    return "";
  return "unknown data regime '" + regime + "' (" + comma_list(names) + ")";
}

void append_rollouts(sim::Environment& env, sim::Behaviour& behaviour, int episodes,
                     std::uint64_t first_seed, core::Source source, core::Dataset& dataset) {
  std::int64_t episode_id = 0;
  for (std::int64_t id : dataset.episode_ids)
    episode_id = std::max(episode_id, id + 1);
  std::vector<Eigen::VectorXd> observations, actions;
  std::vector<double> rewards;
  for (int episode = 0; episode < episodes; ++episode, ++episode_id) {
    observations.clear();
    actions.clear();
    rewards.clear();
    sim::run_episode(env, behaviour, first_seed + episode,
                     [&](const sim::Environment&, const Eigen::VectorXd& observation,
                         const Eigen::VectorXd& action, const sim::StepResult& result) {
                       observations.push_back(observation);
                       actions.push_back(action);
                       rewards.push_back(result.reward);
                     });
    const std::int64_t old_size = dataset.size();
    const std::int64_t added = static_cast<std::int64_t>(observations.size());
    if (old_size == 0) {
      dataset.observations.resize(env.observation_dim(), 0);
      dataset.actions.resize(env.action_dim(), 0);
    }
    dataset.observations.conservativeResize(env.observation_dim(), old_size + added);
    dataset.actions.conservativeResize(env.action_dim(), old_size + added);
    for (std::int64_t k = 0; k < added; ++k) {
      dataset.observations.col(old_size + k) = observations[k];
      dataset.actions.col(old_size + k) = actions[k];
      dataset.episode_ids.push_back(episode_id);
      dataset.sources.push_back(source);
      dataset.rewards.push_back(rewards[k]);
    }
  }
}

bool make_task_dataset(sim::Environment& env, const std::string& regime, int demo_episodes,
                       int suboptimal_episodes, std::uint64_t seed, core::Dataset& dataset,
                       std::string& error) {
  const auto behaviour = [&](const char* name) {
    std::unique_ptr<sim::Behaviour> made = sim::make_behaviour(name, env, error);
    return made;
  };
  // "imperfect_<regime>": the same auxiliary data, demonstrations from the imperfect expert
  const std::string prefix = "imperfect_";
  const bool imperfect = regime.compare(0, prefix.size(), prefix) == 0;
  const std::string auxiliary = imperfect ? regime.substr(prefix.size()) : regime;
  error = regime_error(regime);
  if (!error.empty())
    return false;
  auto demonstrator = behaviour(imperfect ? "imperfect_expert" : "noisy_expert");
  if (!demonstrator)
    return false;
  dataset = core::Dataset{};
  // seeds: demonstrations and auxiliary episodes never share an initial state
  const std::uint64_t base = seed * 100000;
  append_rollouts(env, *demonstrator, demo_episodes, base, core::Source::kDemonstration, dataset);
  const std::uint64_t aux = base + 50000;
  if (auxiliary == "medium") {
    auto degraded = behaviour("degraded");
    if (!degraded)
      return false;
    append_rollouts(env, *degraded, suboptimal_episodes, aux, core::Source::kSuboptimal, dataset);
  } else if (auxiliary == "replay") {
    auto mixture = behaviour("mixture");
    if (!mixture)
      return false;
    append_rollouts(env, *mixture, suboptimal_episodes, aux, core::Source::kSuboptimal, dataset);
  } else {  // medium_expert
    auto degraded = behaviour("degraded");
    auto expert = behaviour("noisy_expert");
    if (!degraded || !expert)
      return false;
    const int half = suboptimal_episodes / 2;
    append_rollouts(env, *degraded, suboptimal_episodes - half, aux, core::Source::kSuboptimal,
                    dataset);
    append_rollouts(env, *expert, half, aux + 20000, core::Source::kSuboptimal, dataset);
  }
  return true;
}

sim::EvaluationSummary evaluate_model(sim::Environment& env, const core::Model& model, int episodes,
                                      std::uint64_t first_seed) {
  const core::PolicyRuntime runtime(model);
  const bool normalized = env.normalized_actions();
  const Eigen::VectorXd low =
      normalized ? Eigen::VectorXd::Constant(env.action_dim(), -1.0) : env.ctrl_low();
  const Eigen::VectorXd high =
      normalized ? Eigen::VectorXd::Constant(env.action_dim(), 1.0) : env.ctrl_high();
  const sim::Policy policy = [&](const Eigen::VectorXd& observation, Eigen::VectorXd& action) {
    runtime.act(observation, action);
    action = action.cwiseMax(low).cwiseMin(high);
  };
  return sim::evaluate(env, policy, episodes, first_seed);
}

bool write_episodes_csv(const std::string& path, const std::string& label, const std::string& task,
                        const sim::EvaluationSummary& summary, std::string& error) {
  std::ostringstream out;
  out.precision(17);  // returns and scores round-trip exactly (runs compare to 1e-9)
  out << "label,task,episode,seed,return,normalized_score,length,termination,rejected_actions\n";
  for (std::size_t i = 0; i < summary.episodes.size(); ++i) {
    const sim::EpisodeSummary& e = summary.episodes[i];
    out << label << "," << task << "," << i << "," << e.seed << "," << e.episode_return << ","
        << e.normalized_score << "," << e.length << "," << sim::termination_reason_name(e.reason)
        << "," << e.rejected_actions << "\n";
  }
  error = core::write_file_atomically(path, out.str());
  return error.empty();
}

}  // namespace adr_imitation::eval
