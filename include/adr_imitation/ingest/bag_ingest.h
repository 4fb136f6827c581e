// Bag ingestion: demonstration and suboptimal rosbags -> core::Dataset, by a data spec, with a
// validation report. Every bag is checked structurally (bag_check.h) before the rosbag API reads
// it; every fault is an error naming bag, topic and cause; faults of single messages are counted
// and tolerated up to DataSpec::max_dropped_fraction.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "adr_imitation/core/dataset.h"
#include "adr_imitation/core/model.h"
#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/observation_composer.h"

namespace adr_imitation::ingest {

/// Messages read from one topic of one bag.
struct TopicReport {
  std::string topic;
  std::string type;
  std::int64_t messages = 0;
  std::int64_t non_monotonic = 0;  ///< observation messages skipped: stamp earlier than the last
};

/// An episode with a gap: actions missing inside it, or actions without an observation within
/// max_slop. Listed in the report with a warning; dropped with episodes.drop_with_gaps.
struct EpisodeGaps {
  std::int64_t episode = 0;  ///< index of the episode in its bag, from 0
  double start = 0.0;        ///< time of its first action
  double end = 0.0;          ///< time of its last action
  std::int64_t pairs = 0;    ///< pairs it has (or would have had, when dropped)
  /// Actions missing, estimated from each interval longer than episodes.action_gap times the
  /// bag's median action interval: round(interval / median) - 1.
  std::int64_t missing_actions = 0;
  double longest_gap = 0.0;           ///< seconds, the longest such interval
  double longest_gap_at = 0.0;        ///< time of the action ending it
  std::int64_t unpaired_actions = 0;  ///< actions dropped as slop_exceeded inside the episode
  bool dropped = false;               ///< left out (episodes.drop_with_gaps)
};

/// An episode of the dataset: where it is in its bag and when, as EpisodeGaps names episodes.
struct KeptEpisode {
  std::int64_t episode = 0;  ///< index of the episode in its bag, from 0 (counting dropped ones)
  double start = 0.0;        ///< time of its first action
  double end = 0.0;          ///< time of its last action
};

/// What one bag contributed.
struct BagReport {
  std::string path;
  core::Source source = core::Source::kDemonstration;
  std::vector<TopicReport> topics;
  std::int64_t actions = 0;  ///< action messages read
  std::int64_t pairs = 0;    ///< pairs kept in the dataset
  /// pairs dropped, indexed by PairStatus (kOk unused)
  std::int64_t dropped[static_cast<int>(PairStatus::kCount)] = {};
  std::int64_t dropped_no_episode_return = 0;  ///< pairs after the last EpisodeResult
  std::int64_t dropped_short_episodes = 0;     ///< pairs of episodes below min_length
  std::int64_t dropped_gap_episodes = 0;       ///< pairs of episodes left out for their gaps
  /// Actions not paired because an earlier action already answered the same observation
  /// (repeated_observation: first_answer); not faults, so not counted as dropped.
  std::int64_t repeated_answers = 0;
  double median_action_interval = 0.0;    ///< seconds, over consecutive actions of an episode
  std::vector<EpisodeGaps> gap_episodes;  ///< every episode with a gap, in order
  /// The first message of each source whose values could not be selected, and why
  /// ("bag 'a.bag', topic '/joint_states': message 3 (t=...): joint 'elbow' is not in ...").
  std::vector<std::string> problems;
  /// Where the bag's first value above the absurd-magnitude limit is, and its field ("" when
  /// none); such a value refuses the run.
  std::string first_absurd;
  std::vector<std::int64_t> episode_lengths;  ///< pairs per kept episode
  /// Every kept episode, in the order of episode_lengths; the bags' kept episodes, in the
  /// report's order, are the dataset's episode ids 0, 1, 2, ...
  std::vector<KeptEpisode> kept_episodes;
  std::int64_t total_dropped() const;
};

/// The validation report of an ingestion (printed, saved beside the model, summarised in it).
struct IngestionReport {
  std::vector<BagReport> bags;
  std::vector<std::string> observation_names;
  std::vector<std::string> action_names;
  core::DatasetSummary summary;            ///< of the final dataset
  std::vector<int> constant_observations;  ///< indices of constant observation dimensions
  std::vector<int> constant_actions;
  std::vector<std::string> warnings;  ///< includes core::validate()'s warnings
  /// What the reader should know that is no fault ("no rewards in the dataset: the
  /// demonstration bags' episodes have no return ..."), printed as "note: " lines.
  std::vector<std::string> notes;
  double seconds = 0.0;  ///< wall time of the ingestion

  std::int64_t messages() const;
  std::int64_t actions() const;
  std::int64_t pairs() const;
  std::int64_t dropped() const;
  /// The full multi-line report.
  std::string to_text() const;
  /// Numbers for the model file's metrics ("ingest_pairs", "ingest_dropped_slop_exceeded", ...).
  core::Metrics metrics() const;
};

/// Outcome of ingest_bags(): ok, or an error naming bag, topic and cause (nothing else valid).
struct IngestionResult {
  bool ok = false;
  std::string error;
  core::Dataset dataset;
  IngestionReport report;  ///< filled as far as ingestion got, also on error
  /// The spec with every dimension resolved (dims of array sources fixed by the data): what the
  /// model file stores, so the policy server knows the vector layout before any message.
  DataSpec resolved_spec;
};

/// Reads `demonstration_bags` (source kDemonstration) and `suboptimal_bags` (kSuboptimal) by
/// `spec` (the spec's own bag lists are not used here; the caller merges them). Fails with a
/// message naming the bag/topic for: a missing file, a file that is not a bag, a truncated or
/// corrupted bag, a missing topic, a wrong message type (or md5), no demonstration bags or no
/// demonstration pairs, an array dimension changing mid-bag (when the spec does not fix it),
/// all pairs of a bag dropped, or more than spec.max_dropped_fraction dropped (per bag or
/// overall), and a dataset that fails core::validate(). `cancel` is polled between messages.
IngestionResult ingest_bags(const DataSpec& spec,
                            const std::vector<std::string>& demonstration_bags,
                            const std::vector<std::string>& suboptimal_bags,
                            const std::atomic<bool>* cancel = nullptr);

}  // namespace adr_imitation::ingest
