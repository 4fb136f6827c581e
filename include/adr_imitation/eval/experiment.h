// In-process experiments on the simulator's tasks (no ROS): datasets from scripted behaviours,
// training, and closed-loop evaluation of trained models with the same environment code the
// simulator node runs.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "adr_imitation/core/dataset.h"
#include "adr_imitation/core/model.h"
#include "adr_imitation/sim/environment.h"
#include "adr_imitation/sim/rollout.h"

namespace adr_imitation::eval {

/// Data regimes of the benchmark: what the auxiliary set D^ is made of.
///   "medium"         degraded expert episodes only
///   "replay"         the simulator's replay-like mixture (noisy expert, degraded, random)
///   "medium_expert"  half degraded, half noisy expert
/// each with demonstrations from the noisy expert, and "imperfect_<regime>" with the same
/// auxiliary data and demonstrations from the imperfect expert (sim/behaviour.h), where
/// cloning the demonstrations copies their mistakes, and "failing_<regime>" with demonstrations
/// from the failing expert, whose mistakes fail the task.
const std::vector<std::string>& regime_names();

/// "" for a name of regime_names(), else "unknown data regime '<name>' (<the names>)".
std::string regime_error(const std::string& regime);

/// Where each sample of a benchmark dataset came from, for the weight diagnostic: the behaviour
/// that produced it ("demonstration" for the demonstrations; "noisy_expert", "degraded" or
/// "random" for the auxiliary data, the mixture's member of each episode) and, for the
/// demonstrations, the distance |a - a_expert| of the action to the clean scripted expert's at
/// the same state (NaN elsewhere).
struct SampleOrigins {
  std::vector<std::string> behaviour;
  std::vector<double> expert_deviation;
};

/// The weight diagnostic of one training: the share of the total regression weight carried by
/// the auxiliary samples of each behaviour ("noisy_expert", ...), by all demonstrations
/// ("demonstration"), and by each quarter of the demonstration samples ranked by their
/// expert deviation ("demonstration_q1" nearest the expert ... "demonstration_q4" farthest).
/// Behaviours without samples are left out; empty when `weights` does not match the origins.
std::vector<std::pair<std::string, double>> weight_shares(const Eigen::VectorXf& weights,
                                                          const SampleOrigins& origins);

/// Rolls out `episodes` episodes of `behaviour` (seeds first_seed, first_seed + 1, ...) and
/// appends every (observation, action, reward) with a fresh episode id and `source`.
void append_rollouts(sim::Environment& env, sim::Behaviour& behaviour, int episodes,
                     std::uint64_t first_seed, core::Source source, core::Dataset& dataset);

/// Demonstrations (noisy or imperfect expert) plus the auxiliary data of `regime`. Returns false
/// with `error` set for an unknown regime or a task without an expert.
/// `origins` (may be null) receives each sample's origin; asking for it leaves the dataset bit
/// for bit the same.
bool make_task_dataset(sim::Environment& env, const std::string& regime, int demo_episodes,
                       int suboptimal_episodes, std::uint64_t seed, core::Dataset& dataset,
                       std::string& error, SampleOrigins* origins = nullptr);

/// Closed-loop deterministic episodes of a model's policy (seeds first_seed...). The policy's
/// actions are clamped to the env's action range.
sim::EvaluationSummary evaluate_model(sim::Environment& env, const core::Model& model, int episodes,
                                      std::uint64_t first_seed);

/// Writes one CSV row per episode (label, task, episode, seed, return, normalized_score, length,
/// termination, rejected_actions) with a header, atomically. False with `error` on failure.
bool write_episodes_csv(const std::string& path, const std::string& label, const std::string& task,
                        const sim::EvaluationSummary& summary, std::string& error);

}  // namespace adr_imitation::eval
