// The density ratio's trust region in state space, and its scale chosen on held-out
// demonstrations. States are in the trainer's normalised units throughout.
//
// Each sample's trust is c = exp(-(r / h)^2 / 2), with r its distance to the nearest
// demonstration state. The bandwidth h is a scale times the demonstrations' spread: the 90th
// percentile of the distances of demonstration states to the nearest demonstration state of
// another group (an episode, or with a single episode one of its contiguous segments), i.e. how
// far the ratio has to reach from some demonstrations to meet the others.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace adr_imitation::core {

/// The group each demonstration sample is left out with: its episode when `episode_ids` holds
/// several, else its segment of the one episode, cut into `segments` contiguous segments in the
/// samples' order (time order); with segments <= 1, or fewer than 2 samples per segment, each
/// sample is its own group (leave one state out).
std::vector<std::int64_t> demonstration_groups(const std::vector<std::int64_t>& episode_ids,
                                               int segments);

/// For each column of `points`, the Euclidean distance to the nearest column of `references`.
/// When `point_groups` and `reference_groups` are given, references of the point's own group
/// are skipped (a point with no reference outside its group gets +inf).
Eigen::VectorXd nearest_distances(const Eigen::MatrixXf& points, const Eigen::MatrixXf& references,
                                  const std::vector<std::int64_t>* point_groups = nullptr,
                                  const std::vector<std::int64_t>* reference_groups = nullptr);

/// The demonstrations' spread: the 90th percentile of each reference's distance to the
/// nearest reference of another group (1 when there is no other group).
double demonstration_spread(const Eigen::MatrixXf& references,
                            const std::vector<std::int64_t>& groups);

/// c = exp(-(distance / bandwidth)^2 / 2) per sample.
Eigen::VectorXd trust_of(const Eigen::VectorXd& distances, double bandwidth);

/// The `k` nearest columns of `candidates` (indices, nearest first) of each column of
/// `queries`: k x queries. Needs k <= candidates.
Eigen::MatrixXi nearest_neighbours(const Eigen::MatrixXf& queries,
                                   const Eigen::MatrixXf& candidates, int k);

/// Mean over the queries of |a_q - sum_j w_j a_j / sum_j w_j|^2, the sums over the query's
/// neighbours j (columns of `neighbours`, indices into `candidate_actions` and `weights`): how
/// well a regression with these weights would predict the queries' actions from the data
/// around them. A query whose neighbours all weigh 0 is predicted by their plain mean.
double weighted_neighbour_error(const Eigen::MatrixXi& neighbours,
                                const Eigen::MatrixXf& query_actions,
                                const Eigen::MatrixXf& candidate_actions,
                                const Eigen::VectorXd& weights);

/// The scales the held-out selection tries (multiples of the spread), smallest first.
const std::vector<double>& trust_scale_candidates();

/// The exponential weights' temperatures the held-out selection tries (weight_temperature 0),
/// smallest first.
const std::vector<double>& weight_temperature_candidates();

}  // namespace adr_imitation::core
