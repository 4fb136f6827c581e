// ingest_bags(): the bags one by one (Ingestion::add_bag: pre-check, read, pair, split), then
// the overall drop limit, the dataset, the spec with every dimension resolved, and the
// dataset's validation with the report's names, ranges and warnings.
#include "adr_imitation/ingest/bag_ingest.h"

#include <chrono>
#include <utility>

#include "adr_imitation/ingest/bag_check.h"
#include "adr_imitation/ingest/drop_limits.h"
#include "bag_ingest_state.h"

namespace adr_imitation::ingest {

namespace detail {

// One bag: the structural pre-check (bag_check.h) before the rosbag API opens it, its messages
// read, then paired and split into episodes.
std::string Ingestion::add_bag(const std::string& path, core::Source source, BagReport& report) {
  report.path = path;
  report.source = source;
  source_ = source;
  const std::string structure = check_bag_structure(path);
  if (!structure.empty())
    return structure;
  const std::string prefix = "bag '" + path + "': ";
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    return prefix + "rosbag cannot read it: " + e.what();
  }
  std::string error;
  try {
    error = read_messages(bag, path, report);
  } catch (const std::exception& e) {
    error = prefix + "reading failed (corrupted bag?): " + e.what();
  }
  bag.close();
  if (!error.empty())
    return error;
  return pair_and_split(path, source, report);
}

}  // namespace detail

IngestionResult ingest_bags(const DataSpec& spec,
                            const std::vector<std::string>& demonstration_bags,
                            const std::vector<std::string>& suboptimal_bags,
                            const std::atomic<bool>* cancel) {
  const auto start = std::chrono::steady_clock::now();
  IngestionResult result;
  if (demonstration_bags.empty()) {
    result.error = "no demonstration data: no demonstration bags were given";
    return result;
  }
  detail::Ingestion ingestion(spec, cancel);
  std::vector<std::pair<std::string, core::Source>> bags;
  for (const std::string& path : demonstration_bags)
    bags.emplace_back(path, core::Source::kDemonstration);
  for (const std::string& path : suboptimal_bags)
    bags.emplace_back(path, core::Source::kSuboptimal);
  for (const auto& [path, source] : bags) {
    BagReport report;
    const std::string error = ingestion.add_bag(path, source, report);
    result.report.bags.push_back(report);
    if (!error.empty()) {
      result.error = error;
      return result;
    }
  }
  result.error = check_overall_drops(result.report, spec.max_dropped_fraction);
  if (!result.error.empty())
    return result;

  // the dataset
  ObservationComposer& composer = ingestion.composer();
  const int observation_dim = composer.dimension();
  const int action_dim = ingestion.action().dimension();
  const auto size = static_cast<Eigen::Index>(ingestion.episode_ids.size());
  core::Dataset& dataset = result.dataset;
  dataset.observations =
      Eigen::Map<const Eigen::MatrixXd>(ingestion.observations.data(), observation_dim, size);
  std::vector<double>().swap(ingestion.observations);
  dataset.actions = Eigen::Map<const Eigen::MatrixXd>(ingestion.actions.data(), action_dim, size);
  std::vector<double>().swap(ingestion.actions);
  dataset.episode_ids = std::move(ingestion.episode_ids);
  dataset.sources = std::move(ingestion.sources);
  dataset.rewards = std::move(ingestion.rewards);
  IngestionReport& report = result.report;
  if (ingestion.missing_returns && !dataset.rewards.empty()) {
    // some episodes have a return and others none: rewards are all or nothing
    dataset.rewards.clear();
    for (core::Source source : {core::Source::kDemonstration, core::Source::kSuboptimal}) {
      if (spec.has_episode_returns(source))
        continue;
      const bool demonstrations = source == core::Source::kDemonstration;
      report.notes.push_back(
          std::string("no rewards in the dataset: the ") +
          (demonstrations ? "demonstration" : "suboptimal") +
          " bags' episodes have no return (reward.source episode_return takes them from the "
          "markers, and " +
          spec.episodes_key(source) + ".split is " +
          episode_split_name(spec.episodes_of(source).split) + "); bc_top cannot rank them");
    }
  }

  // the spec with every dimension explicit (a LaserScan's dim is its rays, not its sectors)
  result.resolved_spec = spec;
  for (int s = 0; s < composer.num_sources(); ++s)
    result.resolved_spec.observation[s] = composer.resolved_source(s);
  if (result.resolved_spec.action.indices.empty() && result.resolved_spec.action.dim == 0)
    result.resolved_spec.action.dim = action_dim;

  report.observation_names = composer.value_names();
  // "/cmd_vel:linear.x", "/arm:elbow.positions", "/joy:axes[1]", "/act:data[0]"
  for (const std::string& name : action_value_names(result.resolved_spec.action))
    report.action_names.push_back(spec.action.topic + ":" + name);
  report.summary = core::summarize(dataset);
  const core::ValidationLimits limits;
  if (dataset.size() > 0) {
    for (int i = 0; i < observation_dim; ++i) {
      if (report.summary.observation_max[i] - report.summary.observation_min[i] <
          limits.constant_tolerance)
        report.constant_observations.push_back(i);
    }
    for (int i = 0; i < action_dim; ++i) {
      if (report.summary.action_max[i] - report.summary.action_min[i] < limits.constant_tolerance)
        report.constant_actions.push_back(i);
    }
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report.summary.demonstration_samples == 0) {
    result.error = "no demonstration data: the demonstration bags produced no pairs";
    return result;
  }
  const core::ValidationReport validation = core::validate(dataset, limits);
  report.warnings = validation.warnings;
  for (const BagReport& bag : report.bags) {
    if (bag.gap_episodes.empty())
      continue;
    std::int64_t missing = 0, unpaired = 0;
    for (const EpisodeGaps& gaps : bag.gap_episodes) {
      missing += gaps.missing_actions;
      unpaired += gaps.unpaired_actions;
    }
    report.warnings.push_back("bag '" + bag.path + "': " + std::to_string(bag.gap_episodes.size()) +
                              " episodes have gaps (" + std::to_string(missing) +
                              " actions missing, " + std::to_string(unpaired) +
                              " without an observation within max_slop)" +
                              (spec.episodes_of(bag.source).drop_with_gaps
                                   ? ", dropped"
                                   : "; kept (" + spec.episodes_key(bag.source) +
                                         ".drop_with_gaps: true leaves them out)") +
                              "; first: " + detail::describe_gaps(bag.gap_episodes.front()));
  }
  if (!validation.ok()) {
    result.error = "the ingested dataset is invalid:\n" + validation.to_string();
    // where the first absurd values came from
    for (const BagReport& bag : report.bags) {
      if (!bag.first_absurd.empty())
        result.error += "\n  at " + bag.first_absurd;
    }
    return result;
  }
  result.ok = true;
  return result;
}

}  // namespace adr_imitation::ingest
