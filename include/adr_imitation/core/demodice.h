// DemoDICE (Kim et al., ICLR 2022), a reward-free peer of ADR from the DICE family, in the same
// trainer: stationary distribution correction estimation with the demonstrations as the target
// and the whole dataset (demonstrations and auxiliary data, the "union") as the data.
//
// 1. A discriminator c(s, a) = sigmoid(z(s, a)) learns to tell the demonstrations from the
//    union by logistic regression; its logit z = log(c / (1 - c)) is the reward r(s, a), the
//    log ratio of the expert's to the union's state-action distribution (clipped to
//    [-kDemoDiceMaxReward, kDemoDiceMaxReward]). As in the paper, a gradient penalty
//    (scalar_network.h) at points between demonstration and union samples keeps it smooth.
// 2. A value network nu(s) minimises, over transitions (s, a, s') of the union and initial
//    states s0 of its episodes,
//      L(nu) = (1 - gamma) mean nu(s0) + (1 + alpha) log mean exp(A / (1 + alpha)),
//      A(s, a, s') = r(s, a) + gamma nu(s') - nu(s),
//    the dual of matching the demonstrations' distribution with a KL penalty alpha towards
//    the union's. The last step of an episode takes s' = s (episodes end by a time limit).
// 3. The policy regresses the union with the weights w = exp(A / (1 + alpha)) of the final nu,
//    normalised to mean 1: the stationary distribution ratio d*(s, a) / d_union(s, a).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "adr_imitation/core/scalar_network.h"

namespace adr_imitation::core {

/// Bound of the reward |r| = |z|: a discriminator that separates perfectly does not make the
/// exponential weights overflow.
inline constexpr float kDemoDiceMaxReward = 10.0f;

/// The discriminator's logistic loss mean_expert softplus(-z) + mean_union softplus(z); with
/// non-null gradients also dLoss/dz of each logit.
double demodice_discriminator_loss(const Eigen::VectorXf& expert_logits,
                                   const Eigen::VectorXf& union_logits,
                                   Eigen::VectorXf* expert_gradient,
                                   Eigen::VectorXf* union_gradient);

/// The value loss L(nu) for a batch of initial-state values nu(s0), and of transitions with
/// values nu(s), nu(s') and rewards r; with non-null gradients also dL/dnu(s0), dL/dnu(s) and
/// dL/dnu(s'). The log-mean-exp is computed without overflow.
double demodice_value_loss(const Eigen::VectorXf& initial_values, const Eigen::VectorXf& values,
                           const Eigen::VectorXf& next_values, const Eigen::VectorXf& rewards,
                           double gamma, double alpha, Eigen::VectorXf* initial_gradient,
                           Eigen::VectorXf* value_gradient, Eigen::VectorXf* next_gradient);

/// w = exp(A / (1 + alpha)) normalised to mean 1 (computed relative to the largest A).
Eigen::VectorXd demodice_weights(const Eigen::VectorXd& advantages, double alpha);

/// The transitions of a dataset whose episodes are contiguous runs of columns: next[i] = i + 1
/// within an episode and i at its last step; `initial` the first column of every episode.
struct Transitions {
  std::vector<std::int64_t> next, initial;
};
Transitions transitions_of(const std::vector<std::int64_t>& episode_ids);

}  // namespace adr_imitation::core
