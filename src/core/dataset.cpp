#include "adr_imitation/core/dataset.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

namespace adr_imitation::core {

std::vector<std::int64_t> Dataset::indices_of(Source source) const {
  std::vector<std::int64_t> indices;
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(sources.size()); ++i) {
    if (sources[i] == source)
      indices.push_back(i);
  }
  return indices;
}

void Dataset::append(const Dataset& other) {
  if (size() == 0) {
    *this = other;
    return;
  }
  std::int64_t offset = 0;
  for (std::int64_t id : episode_ids)
    offset = std::max(offset, id + 1);
  const std::int64_t old_size = size();
  observations.conservativeResize(Eigen::NoChange, old_size + other.size());
  observations.rightCols(other.size()) = other.observations;
  actions.conservativeResize(Eigen::NoChange, old_size + other.size());
  actions.rightCols(other.size()) = other.actions;
  for (std::int64_t id : other.episode_ids)
    episode_ids.push_back(id + offset);
  sources.insert(sources.end(), other.sources.begin(), other.sources.end());
  rewards.insert(rewards.end(), other.rewards.begin(), other.rewards.end());
}

std::string ValidationReport::to_string() const {
  std::ostringstream out;
  for (const auto& error : errors)
    out << "error: " << error << "\n";
  for (const auto& warning : warnings)
    out << "warning: " << warning << "\n";
  return out.str();
}

namespace {

// first non-finite or absurd entry of a block, reported with its place
void check_values(const Eigen::MatrixXd& values, const char* what, const Dataset& dataset,
                  const ValidationLimits& limits, ValidationReport& report) {
  std::int64_t non_finite = 0;
  std::int64_t absurd = 0;
  std::string first_non_finite, first_absurd;
  for (Eigen::Index col = 0; col < values.cols(); ++col) {
    for (Eigen::Index row = 0; row < values.rows(); ++row) {
      const double value = values(row, col);
      std::ostringstream where;
      if (!std::isfinite(value) || std::abs(value) > limits.absurd_magnitude) {
        where << what << " sample " << col << " dimension " << row;
        if (col < static_cast<Eigen::Index>(dataset.episode_ids.size())) {
          where << " (episode " << dataset.episode_ids[col] << ")";
        }
        where << " is " << value;
      }
      if (!std::isfinite(value)) {
        if (non_finite++ == 0)
          first_non_finite = where.str();
      } else if (std::abs(value) > limits.absurd_magnitude) {
        if (absurd++ == 0)
          first_absurd = where.str();
      }
    }
  }
  if (non_finite > 0) {
    std::ostringstream message;
    message << non_finite << " non-finite " << what << " value(s); first: " << first_non_finite;
    report.errors.push_back(message.str());
  }
  if (absurd > 0) {
    std::ostringstream message;
    message << absurd << " " << what << " value(s) with magnitude above " << limits.absurd_magnitude
            << "; first: " << first_absurd;
    report.errors.push_back(message.str());
  }
}

}  // namespace

ValidationReport validate(const Dataset& dataset, const ValidationLimits& limits) {
  ValidationReport report;
  const std::int64_t size = dataset.size();
  if (size == 0) {
    report.errors.push_back("dataset is empty: no samples");
    return report;
  }
  if (dataset.observation_dim() == 0)
    report.errors.push_back("observations have dimension 0");
  if (dataset.action_dim() == 0)
    report.errors.push_back("actions have dimension 0");
  const auto check_length = [&](std::int64_t length, const char* what) {
    if (length != size) {
      std::ostringstream message;
      message << "mismatched dimensions: " << size << " observations but " << length << " " << what;
      report.errors.push_back(message.str());
    }
  };
  check_length(dataset.actions.cols(), "actions");
  check_length(static_cast<std::int64_t>(dataset.episode_ids.size()), "episode ids");
  check_length(static_cast<std::int64_t>(dataset.sources.size()), "source tags");
  if (dataset.has_rewards()) {
    check_length(static_cast<std::int64_t>(dataset.rewards.size()), "rewards");
  }
  if (!report.ok())
    return report;

  if (std::none_of(dataset.sources.begin(), dataset.sources.end(),
                   [](Source s) { return s == Source::kDemonstration; })) {
    report.errors.push_back("no demonstration samples: the expert set D* is empty");
  }
  check_values(dataset.observations, "observation", dataset, limits, report);
  check_values(dataset.actions, "action", dataset, limits, report);
  if (dataset.has_rewards()) {
    for (std::int64_t i = 0; i < size; ++i) {
      if (!std::isfinite(dataset.rewards[i])) {
        std::ostringstream message;
        message << "reward of sample " << i << " (episode " << dataset.episode_ids[i] << ") is "
                << dataset.rewards[i];
        report.errors.push_back(message.str());
        break;
      }
    }
  }
  if (!report.ok())
    return report;

  const auto check_constant = [&](const Eigen::MatrixXd& values, const char* what) {
    for (Eigen::Index row = 0; row < values.rows(); ++row) {
      const double range = values.row(row).maxCoeff() - values.row(row).minCoeff();
      if (range <= limits.constant_tolerance) {
        std::ostringstream message;
        message << what << " dimension " << row << " is constant (" << values(row, 0)
                << "); it carries no information";
        report.warnings.push_back(message.str());
      }
    }
  };
  check_constant(dataset.observations, "observation");
  check_constant(dataset.actions, "action");
  return report;
}

std::vector<std::pair<std::int64_t, double>> episode_returns(const Dataset& dataset) {
  std::map<std::int64_t, double> returns;
  for (std::int64_t i = 0; i < dataset.size(); ++i) {
    returns[dataset.episode_ids[i]] += dataset.has_rewards() ? dataset.rewards[i] : 0.0;
  }
  return {returns.begin(), returns.end()};
}

DatasetSummary summarize(const Dataset& dataset) {
  DatasetSummary summary;
  summary.samples = dataset.size();
  std::map<std::int64_t, Source> episode_source;
  for (std::int64_t i = 0; i < dataset.size(); ++i) {
    if (dataset.sources[i] == Source::kDemonstration) {
      ++summary.demonstration_samples;
    } else {
      ++summary.suboptimal_samples;
    }
    episode_source[dataset.episode_ids[i]] = dataset.sources[i];
  }
  summary.episodes = static_cast<std::int64_t>(episode_source.size());
  for (const auto& [id, source] : episode_source) {
    if (source == Source::kDemonstration)
      ++summary.demonstration_episodes;
  }
  summary.has_rewards = dataset.has_rewards();
  summary.mean_demonstration_return = std::numeric_limits<double>::quiet_NaN();
  summary.mean_suboptimal_return = std::numeric_limits<double>::quiet_NaN();
  if (dataset.has_rewards()) {
    double demo_sum = 0.0, sub_sum = 0.0;
    std::int64_t demo_count = 0, sub_count = 0;
    for (const auto& [id, value] : episode_returns(dataset)) {
      if (episode_source[id] == Source::kDemonstration) {
        demo_sum += value;
        ++demo_count;
      } else {
        sub_sum += value;
        ++sub_count;
      }
    }
    if (demo_count > 0)
      summary.mean_demonstration_return = demo_sum / demo_count;
    if (sub_count > 0)
      summary.mean_suboptimal_return = sub_sum / sub_count;
  }
  if (dataset.size() > 0) {
    summary.observation_min = dataset.observations.rowwise().minCoeff();
    summary.observation_max = dataset.observations.rowwise().maxCoeff();
    summary.action_min = dataset.actions.rowwise().minCoeff();
    summary.action_max = dataset.actions.rowwise().maxCoeff();
  }
  return summary;
}

Normalizer Normalizer::fit(const Dataset& dataset, double action_margin,
                           std::vector<std::string>* warnings) {
  Normalizer normalizer;
  const double count = static_cast<double>(dataset.size());
  normalizer.state_mean = dataset.observations.rowwise().sum() / count;
  normalizer.state_scale =
      ((dataset.observations.colwise() - normalizer.state_mean).array().square().rowwise().sum() /
       count)
          .sqrt()
          .matrix();
  for (Eigen::Index i = 0; i < normalizer.state_scale.size(); ++i) {
    if (!(normalizer.state_scale(i) > 1e-8)) {
      normalizer.state_scale(i) = 1.0;
      if (warnings != nullptr) {
        warnings->push_back("normaliser: observation dimension " + std::to_string(i) +
                            " is constant; its scale is set to 1");
      }
    }
  }
  const Eigen::VectorXd low = dataset.actions.rowwise().minCoeff();
  const Eigen::VectorXd high = dataset.actions.rowwise().maxCoeff();
  normalizer.action_center = 0.5 * (low + high);
  normalizer.action_scale = 0.5 * (high - low) * (1.0 + action_margin);
  for (Eigen::Index i = 0; i < normalizer.action_scale.size(); ++i) {
    if (!(normalizer.action_scale(i) > 1e-8)) {
      normalizer.action_scale(i) = 1.0;
      if (warnings != nullptr) {
        warnings->push_back("normaliser: action dimension " + std::to_string(i) +
                            " is constant; its scale is set to 1");
      }
    }
  }
  return normalizer;
}

Eigen::MatrixXf Normalizer::normalize_states(const Eigen::MatrixXd& states) const {
  return ((states.colwise() - state_mean).array().colwise() / state_scale.array())
      .matrix()
      .cast<float>();
}

Eigen::MatrixXf Normalizer::normalize_actions(const Eigen::MatrixXd& actions) const {
  return ((actions.colwise() - action_center).array().colwise() / action_scale.array())
      .matrix()
      .cast<float>();
}

}  // namespace adr_imitation::core
