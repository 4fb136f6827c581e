// Pairing actions with observations: every action with the newest message of each source
// (repeated answers set apart), the per-pair rewards, and pair_and_split(), which runs a bag's
// steps after reading and appends its kept pairs to the dataset.
#include <algorithm>
#include <cmath>

#include "adr_imitation/ingest/drop_limits.h"
#include "bag_ingest_state.h"

namespace adr_imitation::ingest::detail {

// Step 1 of a bag: pair every action with the newest message of each source at or before it.
// An action answering the same observation as the previous pair is a repeated answer: the
// simulator applied the first one only. An adr_imitation/Action says which observation it
// answers (observation_stamp); for other types an action at the same time as the previous pair
// whose sources' messages are the same ones (a frozen sim clock) is taken as repeated. An
// action pairing with an older observation only because newer ones were lost is not.
void Ingestion::pair_actions(BagReport& report, BagPairs& pairs) {
  const int sources_count = composer_.num_sources();
  const std::int64_t action_count = static_cast<std::int64_t>(action_stream_.times.size());
  const bool first_answer_only = spec_.repeated_observation == RepeatedObservation::kFirstAnswer;
  std::vector<std::size_t> cursor(sources_count, 0);
  std::vector<std::size_t> picks(sources_count, 0);
  pairs.kept.clear();
  pairs.chosen.assign(sources_count, {});
  pairs.outcome.assign(action_count, PairStatus::kOk);
  pairs.repeated.assign(action_count, false);
  for (std::int64_t k = 0; k < action_count; ++k) {
    PairStatus status = action_stream_.status[k];
    const double t = action_stream_.times[k];
    for (int s = 0; s < sources_count && status == PairStatus::kOk; ++s) {
      const Stream& stream = streams_[s];
      std::size_t& p = cursor[s];
      while (p + 1 < stream.times.size() && stream.times[p + 1] <= t)
        ++p;
      const bool have = !stream.times.empty() && stream.times[p] <= t;
      status = pair_rule(have, have ? stream.times[p] : 0.0,
                         have ? stream.status[p] : ValueStatus::kOk, t, spec_.max_slop);
      picks[s] = p;
    }
    pairs.outcome[k] = status;
    if (status != PairStatus::kOk) {
      ++report.dropped[static_cast<int>(status)];
      continue;
    }
    if (first_answer_only && !pairs.kept.empty()) {
      const std::int64_t last = pairs.kept.back();
      const double answers = action_stream_.answers[k];
      bool same = answers == action_stream_.answers[last];
      if (std::isnan(answers)) {
        same = t == action_stream_.times[last];
        for (int s = 0; s < sources_count && same; ++s)
          same = streams_[s].times[picks[s]] == streams_[s].times[pairs.chosen[s].back()];
      }
      if (same) {
        pairs.repeated[k] = true;
        ++report.repeated_answers;
        continue;
      }
    }
    pairs.kept.push_back(k);
    for (int s = 0; s < sources_count; ++s)
      pairs.chosen[s].push_back(picks[s]);
  }
}

// Step 6: per-pair rewards of this bag (empty without a reward source). Episodes without a
// return (their role does not split at the markers) get zeros and mark the dataset as without
// rewards.
std::vector<double> Ingestion::pair_rewards(const BagPairs& pairs) {
  std::vector<double> rewards;
  if (spec_.reward.source == RewardSource::kNone)
    return rewards;
  const std::size_t count = pairs.kept.size();
  rewards.assign(count, 0.0);
  if (spec_.reward.source == RewardSource::kEpisodeReturn && !spec_.has_episode_returns(source_)) {
    missing_returns = missing_returns || count > 0;
    return rewards;
  }
  if (spec_.reward.source == RewardSource::kEpisodeReturn) {
    for (std::size_t i = 0; i < count; ++i) {
      const std::int64_t e = pairs.local[i];
      if (e >= 0 && pairs.global[e] >= 0)
        rewards[i] = marker_returns_[e] / static_cast<double>(pairs.lengths[e]);
    }
    return rewards;
  }
  std::vector<double> times(count);
  for (std::size_t i = 0; i < count; ++i)
    times[i] = action_stream_.times[pairs.kept[i]];
  for (const auto& [time, value] : reward_messages_) {
    const auto it = std::upper_bound(times.begin(), times.end(), time);
    if (it == times.begin())
      continue;
    rewards[(it - times.begin()) - 1] += value;
  }
  return rewards;
}

// A bag after reading: pairs (step 1), episodes and their gaps (steps 2-4,
// bag_ingest_episodes.cpp), the bag's drop limit (step 5), rewards (step 6); then the pairs
// of the kept episodes are appended to the dataset's columns.
std::string Ingestion::pair_and_split(const std::string& path, core::Source source,
                                      BagReport& report) {
  const std::string prefix = "bag '" + path + "'";
  report.actions = static_cast<std::int64_t>(action_stream_.times.size());
  if (report.actions == 0)
    return prefix + ", topic '" + spec_.action.topic + "': no action messages";
  BagPairs pairs;
  pair_actions(report, pairs);
  assign_episodes(pairs);
  find_gaps(pairs, report);
  select_episodes(pairs, report);
  const std::string error = check_bag_drops(prefix, report, spec_.max_dropped_fraction);
  if (!error.empty())
    return error;
  const std::vector<double> bag_rewards = pair_rewards(pairs);

  // append the kept pairs
  const int sources_count = composer_.num_sources();
  const int action_dim = action_.dimension();
  for (std::size_t i = 0; i < pairs.kept.size(); ++i) {
    const std::int64_t e = pairs.local[i];
    if (e < 0 || pairs.global[e] < 0)
      continue;
    for (int s = 0; s < sources_count; ++s) {
      const int dim = composer_.source_dimension(s);
      const double* values = streams_[s].values.data() + pairs.chosen[s][i] * dim;
      observations.insert(observations.end(), values, values + dim);
    }
    const double* values = action_stream_.values.data() + pairs.kept[i] * action_dim;
    actions.insert(actions.end(), values, values + action_dim);
    episode_ids.push_back(pairs.global[e]);
    sources.push_back(source);
    if (!bag_rewards.empty())
      rewards.push_back(bag_rewards[i]);
    ++report.pairs;
  }
  return "";
}

}  // namespace adr_imitation::ingest::detail
