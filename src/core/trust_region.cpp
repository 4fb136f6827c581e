#include "adr_imitation/core/trust_region.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "adr_imitation/core/statistics.h"

namespace adr_imitation::core {

namespace {

// squared distances of a block of points to every reference, by one matrix product
// (|x - y|^2 = |x|^2 + |y|^2 - 2 x.y): block x references
Eigen::MatrixXf squared_distances(const Eigen::Ref<const Eigen::MatrixXf>& block,
                                  const Eigen::MatrixXf& references,
                                  const Eigen::RowVectorXf& reference_norms) {
  Eigen::MatrixXf distances = -2.0f * (block.transpose() * references);
  distances.colwise() += block.colwise().squaredNorm().transpose();
  distances.rowwise() += reference_norms;
  return distances;
}

constexpr Eigen::Index kBlock = 2048;

}  // namespace

std::vector<std::int64_t> demonstration_groups(const std::vector<std::int64_t>& episode_ids,
                                               int segments) {
  std::vector<std::int64_t> groups = episode_ids;
  const bool several_episodes = std::any_of(groups.begin(), groups.end(),
                                            [&](std::int64_t id) { return id != groups.front(); });
  if (several_episodes)
    return groups;
  const std::size_t count = groups.size();
  const auto cuts = static_cast<std::size_t>(std::max(segments, 1));
  for (std::size_t k = 0; k < count; ++k) {
    groups[k] = cuts > 1 && count >= 2 * cuts ? static_cast<std::int64_t>(k * cuts / count)
                                              : static_cast<std::int64_t>(k);
  }
  return groups;
}

Eigen::VectorXd nearest_distances(const Eigen::MatrixXf& points, const Eigen::MatrixXf& references,
                                  const std::vector<std::int64_t>* point_groups,
                                  const std::vector<std::int64_t>* reference_groups) {
  const Eigen::RowVectorXf reference_norms = references.colwise().squaredNorm();
  const bool grouped = point_groups != nullptr && reference_groups != nullptr;
  Eigen::VectorXd result(points.cols());
  for (Eigen::Index begin = 0; begin < points.cols(); begin += kBlock) {
    const Eigen::Index size = std::min(kBlock, points.cols() - begin);
    const auto block = points.middleCols(begin, size);
    Eigen::MatrixXf distances = squared_distances(block, references, reference_norms);
    if (grouped) {
      for (Eigen::Index i = 0; i < size; ++i) {
        for (Eigen::Index j = 0; j < distances.cols(); ++j) {
          if ((*reference_groups)[j] == (*point_groups)[begin + i])
            distances(i, j) = std::numeric_limits<float>::infinity();
        }
      }
    }
    // the product finds the nearest reference; its distance is then computed exactly (the
    // expansion loses the exact zero of a state to itself)
    for (Eigen::Index i = 0; i < size; ++i) {
      Eigen::Index best = 0;
      const float nearest = distances.row(i).minCoeff(&best);
      result(begin + i) =
          std::isinf(nearest)
              ? std::numeric_limits<double>::infinity()
              : std::sqrt(static_cast<double>((block.col(i) - references.col(best)).squaredNorm()));
    }
  }
  return result;
}

double demonstration_spread(const Eigen::MatrixXf& references,
                            const std::vector<std::int64_t>& groups) {
  if (references.cols() < 2)
    return 1.0;
  const Eigen::VectorXd distances = nearest_distances(references, references, &groups, &groups);
  if (!distances.allFinite())  // a single group
    return 1.0;
  return quantile(distances, 0.9);
}

Eigen::VectorXd trust_of(const Eigen::VectorXd& distances, double bandwidth) {
  return (-0.5 * (distances / bandwidth).array().square()).exp().matrix();
}

Eigen::MatrixXi nearest_neighbours(const Eigen::MatrixXf& queries,
                                   const Eigen::MatrixXf& candidates, int k) {
  const Eigen::RowVectorXf candidate_norms = candidates.colwise().squaredNorm();
  Eigen::MatrixXi result(k, queries.cols());
  std::vector<int> order(static_cast<std::size_t>(candidates.cols()));
  for (Eigen::Index begin = 0; begin < queries.cols(); begin += kBlock) {
    const Eigen::Index size = std::min(kBlock, queries.cols() - begin);
    const Eigen::MatrixXf distances =
        squared_distances(queries.middleCols(begin, size), candidates, candidate_norms);
    for (Eigen::Index i = 0; i < size; ++i) {
      std::iota(order.begin(), order.end(), 0);
      // ties by index, so that the choice does not depend on the sort's implementation
      const auto closer = [&](int a, int b) {
        return distances(i, a) < distances(i, b) || (distances(i, a) == distances(i, b) && a < b);
      };
      std::partial_sort(order.begin(), order.begin() + k, order.end(), closer);
      for (int n = 0; n < k; ++n)
        result(n, begin + i) = order[static_cast<std::size_t>(n)];
    }
  }
  return result;
}

double weighted_neighbour_error(const Eigen::MatrixXi& neighbours,
                                const Eigen::MatrixXf& query_actions,
                                const Eigen::MatrixXf& candidate_actions,
                                const Eigen::VectorXd& weights) {
  double total = 0.0;
  Eigen::VectorXd prediction(candidate_actions.rows()), plain(candidate_actions.rows());
  for (Eigen::Index q = 0; q < neighbours.cols(); ++q) {
    prediction.setZero();
    plain.setZero();
    double weight_sum = 0.0;
    for (Eigen::Index n = 0; n < neighbours.rows(); ++n) {
      const int j = neighbours(n, q);
      const Eigen::VectorXd action = candidate_actions.col(j).cast<double>();
      prediction += weights(j) * action;
      plain += action;
      weight_sum += weights(j);
    }
    const Eigen::VectorXd predicted =
        weight_sum > 0.0 ? Eigen::VectorXd(prediction / weight_sum)
                         : Eigen::VectorXd(plain / static_cast<double>(neighbours.rows()));
    total += (query_actions.col(q).cast<double>() - predicted).squaredNorm();
  }
  return neighbours.cols() > 0 ? total / static_cast<double>(neighbours.cols()) : 0.0;
}

// Not above 2: the held-out demonstrations lie about one spread from the kept ones, so the
// check has no evidence for the ratio further out. With 4 and 8 allowed, it chose them on the
// pendulum with five demonstrations, and the policy failed where 2 kept it (docs/evaluation.md).
const std::vector<double>& trust_scale_candidates() {
  static const std::vector<double> scales = {0.25, 0.5, 1.0, 2.0};
  return scales;
}

// From the sharp ratio of the paper's form (T = 1) to nearly uniform weights inside the trust
// region; above 8 the weights differ from plain BC by less than the held-out error's noise.
const std::vector<double>& weight_temperature_candidates() {
  static const std::vector<double> temperatures = {1.0, 2.0, 4.0, 8.0};
  return temperatures;
}

}  // namespace adr_imitation::core
