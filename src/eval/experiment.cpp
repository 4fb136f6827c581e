#include "adr_imitation/eval/experiment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "adr_imitation/core/atomic_file.h"
#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/sim/behaviour.h"

namespace adr_imitation::eval {

namespace {
// The demonstrator, and beside it the clean scripted expert at the same states: its action is
// recorded, never applied, so the episode is the demonstrator's bit for bit.
class BesideTheExpert : public sim::Behaviour {
 public:
  BesideTheExpert(sim::Behaviour& demonstrator, sim::Expert& expert)
      : demonstrator_(demonstrator), expert_(expert) {}
  const std::string& name() const override { return demonstrator_.name(); }
  void reset(std::uint64_t seed) override {
    demonstrator_.reset(seed);
    expert_.reset(seed);
  }
  void act(const sim::Environment& env, const Eigen::VectorXd& observation,
           Eigen::VectorXd& action) override {
    expert_action_ = action;
    expert_.act(env, observation, expert_action_);
    demonstrator_.act(env, observation, action);
    deviations_.push_back((action - expert_action_).norm());
  }
  std::vector<double>& deviations() { return deviations_; }

 private:
  sim::Behaviour& demonstrator_;
  sim::Expert& expert_;
  Eigen::VectorXd expert_action_;
  std::vector<double> deviations_;
};

// The behaviour's name without the mixture's prefix ("mixture/random" -> "random")
std::string member_name(const std::string& name) {
  const std::size_t slash = name.rfind('/');
  return slash == std::string::npos ? name : name.substr(slash + 1);
}

// "a, b, c"
std::string comma_list(const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& name : names)
    list += (list.empty() ? "" : ", ") + name;
  return list;
}
}  // namespace

const std::vector<std::string>& regime_names() {
  static const std::vector<std::string> names = {
      "medium",           "replay",           "medium_expert",
      "imperfect_medium", "imperfect_replay", "imperfect_medium_expert",
      "failing_medium",   "failing_replay",   "failing_medium_expert"};
  return names;
}

std::string regime_error(const std::string& regime) {
  const std::vector<std::string>& names = regime_names();
  if (std::find(names.begin(), names.end(), regime) != names.end())
    return "";
  return "unknown data regime '" + regime + "' (" + comma_list(names) + ")";
}

namespace {
// append_rollouts() that also records each sample's behaviour into `origins` (may be null)
void append_with_origins(sim::Environment& env, sim::Behaviour& behaviour, int episodes,
                         std::uint64_t first_seed, core::Source source, core::Dataset& dataset,
                         SampleOrigins* origins) {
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
      if (origins != nullptr) {
        origins->behaviour.push_back(source == core::Source::kDemonstration
                                         ? std::string("demonstration")
                                         : member_name(behaviour.name()));
        origins->expert_deviation.push_back(std::nan(""));
      }
    }
  }
}
}  // namespace

void append_rollouts(sim::Environment& env, sim::Behaviour& behaviour, int episodes,
                     std::uint64_t first_seed, core::Source source, core::Dataset& dataset) {
  append_with_origins(env, behaviour, episodes, first_seed, source, dataset, nullptr);
}

std::vector<std::pair<std::string, double>> weight_shares(const Eigen::VectorXf& weights,
                                                          const SampleOrigins& origins) {
  std::vector<std::pair<std::string, double>> shares;
  const std::size_t count = origins.behaviour.size();
  if (static_cast<std::size_t>(weights.size()) != count || count == 0 ||
      origins.expert_deviation.size() != count)
    return shares;
  const double total = weights.cast<double>().sum();
  if (!(total > 0.0))
    return shares;
  std::vector<std::string> names;  // in order of first appearance
  std::vector<double> sums;
  std::vector<std::pair<double, std::size_t>> demonstrations;  // (deviation, sample)
  for (std::size_t i = 0; i < count; ++i) {
    const std::string& name = origins.behaviour[i];
    const std::size_t slot =
        static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
    if (slot == names.size()) {
      names.push_back(name);
      sums.push_back(0.0);
    }
    sums[slot] += weights(static_cast<Eigen::Index>(i));
    if (name == "demonstration")
      demonstrations.emplace_back(origins.expert_deviation[i], i);
  }
  for (std::size_t k = 0; k < names.size(); ++k)
    shares.emplace_back(names[k], sums[k] / total);
  // quarters by deviation, nearest first; ties broken by the sample's position
  std::sort(demonstrations.begin(), demonstrations.end());
  const std::size_t n = demonstrations.size();
  for (std::size_t quarter = 0; quarter < 4 && n > 0; ++quarter) {
    double sum = 0.0;
    for (std::size_t k = quarter * n / 4; k < (quarter + 1) * n / 4; ++k)
      sum += weights(static_cast<Eigen::Index>(demonstrations[k].second));
    shares.emplace_back("demonstration_q" + std::to_string(quarter + 1), sum / total);
  }
  return shares;
}

bool make_task_dataset(sim::Environment& env, const std::string& regime, int demo_episodes,
                       int suboptimal_episodes, std::uint64_t seed, core::Dataset& dataset,
                       std::string& error, SampleOrigins* origins) {
  const auto behaviour = [&](const char* name) {
    std::unique_ptr<sim::Behaviour> made = sim::make_behaviour(name, env, error);
    return made;
  };
  // "imperfect_<regime>" and "failing_<regime>": the same auxiliary data, demonstrations from
  // the imperfect or the failing expert
  error = regime_error(regime);
  if (!error.empty())
    return false;
  std::string auxiliary = regime, demonstrator_name = "noisy_expert";
  for (const char* kind : {"imperfect", "failing"}) {
    const std::string prefix = std::string(kind) + "_";
    if (regime.compare(0, prefix.size(), prefix) == 0) {
      auxiliary = regime.substr(prefix.size());
      demonstrator_name = std::string(kind) + "_expert";
    }
  }
  auto demonstrator = behaviour(demonstrator_name.c_str());
  if (!demonstrator)
    return false;
  dataset = core::Dataset{};
  if (origins != nullptr)
    *origins = SampleOrigins{};
  // seeds: demonstrations and auxiliary episodes never share an initial state
  const std::uint64_t base = seed * 100000;
  if (origins != nullptr) {
    std::unique_ptr<sim::Expert> expert = sim::make_expert(env, error);
    if (!expert)
      return false;
    BesideTheExpert beside(*demonstrator, *expert);
    append_with_origins(env, beside, demo_episodes, base, core::Source::kDemonstration, dataset,
                        origins);
    if (beside.deviations().size() != origins->expert_deviation.size()) {
      error = "the demonstrations' expert deviations do not match their samples";
      return false;
    }
    origins->expert_deviation = beside.deviations();
  } else {
    append_rollouts(env, *demonstrator, demo_episodes, base, core::Source::kDemonstration, dataset);
  }
  const std::uint64_t aux = base + 50000;
  if (auxiliary == "medium") {
    auto degraded = behaviour("degraded");
    if (!degraded)
      return false;
    append_with_origins(env, *degraded, suboptimal_episodes, aux, core::Source::kSuboptimal,
                        dataset, origins);
  } else if (auxiliary == "replay") {
    auto mixture = behaviour("mixture");
    if (!mixture)
      return false;
    append_with_origins(env, *mixture, suboptimal_episodes, aux, core::Source::kSuboptimal, dataset,
                        origins);
  } else {  // medium_expert
    auto degraded = behaviour("degraded");
    auto expert = behaviour("noisy_expert");
    if (!degraded || !expert)
      return false;
    const int half = suboptimal_episodes / 2;
    append_with_origins(env, *degraded, suboptimal_episodes - half, aux, core::Source::kSuboptimal,
                        dataset, origins);
    append_with_origins(env, *expert, half, aux + 20000, core::Source::kSuboptimal, dataset,
                        origins);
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
