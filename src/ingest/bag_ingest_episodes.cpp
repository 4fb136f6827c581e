// Episode splitting: the episode of every action (one per bag, at marker messages or at time
// gaps), the gaps inside episodes against the bag's median action interval, and which episodes
// enter the dataset (min_length, drop_with_gaps, pairs after the last episode result).
#include <algorithm>
#include <cmath>

#include "bag_ingest_state.h"

namespace adr_imitation::ingest::detail {

// Step 2: the episode of every action of the bag (local index, from 0), and how many episodes
// the bag has. Markers are put in time order first: header stamps need not arrive in order.
void Ingestion::assign_episodes(BagPairs& pairs) {
  const std::int64_t action_count = static_cast<std::int64_t>(action_stream_.times.size());
  pairs.action_episode.assign(action_count, 0);
  pairs.episodes = 1;
  if (episodes().split == EpisodeSplit::kTopic) {
    if (!std::is_sorted(marker_times_.begin(), marker_times_.end())) {
      std::vector<std::size_t> order(marker_times_.size());
      for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = i;
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return marker_times_[a] < marker_times_[b];
      });
      std::vector<double> times, returns;
      for (std::size_t i : order) {
        times.push_back(marker_times_[i]);
        if (i < marker_returns_.size())
          returns.push_back(marker_returns_[i]);
      }
      marker_times_.swap(times);
      if (returns.size() == marker_returns_.size())
        marker_returns_.swap(returns);
    }
    pairs.episodes = static_cast<std::int64_t>(marker_times_.size()) + 1;
    for (std::int64_t k = 0; k < action_count; ++k)
      pairs.action_episode[k] =
          std::lower_bound(marker_times_.begin(), marker_times_.end(), action_stream_.times[k]) -
          marker_times_.begin();
  } else if (episodes().split == EpisodeSplit::kTimeGap) {
    // a new episode where the gap between consecutive paired actions exceeds `gap`; actions
    // without a pair belong to the episode of the pair before them
    std::int64_t episode = 0;
    double last_paired = 0.0;
    bool any_paired = false;
    for (std::int64_t k = 0; k < action_count; ++k) {
      const bool paired = pairs.outcome[k] == PairStatus::kOk && !pairs.repeated[k];
      if (paired) {
        if (any_paired && action_stream_.times[k] - last_paired > episodes().gap)
          ++episode;
        last_paired = action_stream_.times[k];
        any_paired = true;
      }
      pairs.action_episode[k] = episode;
    }
    pairs.episodes = episode + 1;
  }
}

// Step 3: gaps inside episodes. Intervals between consecutive actions of one episode are
// compared with the bag's median interval (robust to a few gaps); actions dropped for a stale
// observation count as unpaired. Both are reported per episode.
void Ingestion::find_gaps(BagPairs& pairs, BagReport& report) {
  const std::int64_t action_count = static_cast<std::int64_t>(action_stream_.times.size());
  std::vector<double> intervals;
  std::int64_t previous = -1;
  for (std::int64_t k = 0; k < action_count; ++k) {
    if (pairs.outcome[k] == PairStatus::kNonMonotonic)
      continue;
    if (previous >= 0 && pairs.action_episode[previous] == pairs.action_episode[k])
      intervals.push_back(action_stream_.times[k] - action_stream_.times[previous]);
    previous = k;
  }
  double median = 0.0;
  if (!intervals.empty()) {
    std::nth_element(intervals.begin(), intervals.begin() + intervals.size() / 2, intervals.end());
    median = intervals[intervals.size() / 2];
  }
  report.median_action_interval = median;
  pairs.gaps.assign(pairs.episodes, EpisodeGaps{});
  std::vector<bool> seen(pairs.episodes, false);
  previous = -1;
  for (std::int64_t k = 0; k < action_count; ++k) {
    if (pairs.outcome[k] == PairStatus::kNonMonotonic)
      continue;
    const std::int64_t e = pairs.action_episode[k];
    EpisodeGaps& gaps = pairs.gaps[e];
    const double t = action_stream_.times[k];
    if (!seen[e]) {
      seen[e] = true;
      gaps.episode = e;
      gaps.start = t;
    }
    gaps.end = t;
    if (pairs.outcome[k] == PairStatus::kSlopExceeded)
      ++gaps.unpaired_actions;
    if (previous >= 0 && pairs.action_episode[previous] == e && median > 0) {
      const double interval = t - action_stream_.times[previous];
      if (interval > episodes().action_gap * median) {
        gaps.missing_actions += std::max<std::int64_t>(1, std::llround(interval / median) - 1);
        if (interval > gaps.longest_gap) {
          gaps.longest_gap = interval;
          gaps.longest_gap_at = t;
        }
      }
    }
    previous = k;
  }
}

// Step 4: the dataset episodes: local episode -> global id (-1 = left out), lengths, and the
// per-pair episode (-1 for pairs after the last episode result when returns come from it).
void Ingestion::select_episodes(BagPairs& pairs, BagReport& report) {
  const std::size_t count = pairs.kept.size();
  pairs.local.assign(count, 0);
  for (std::size_t i = 0; i < count; ++i) {
    pairs.local[i] = pairs.action_episode[pairs.kept[i]];
    if (episodes().split == EpisodeSplit::kTopic &&
        spec_.reward.source == RewardSource::kEpisodeReturn &&
        pairs.local[i] == static_cast<std::int64_t>(marker_times_.size())) {
      pairs.local[i] = -1;
      ++report.dropped_no_episode_return;
    }
  }
  pairs.lengths.assign(pairs.episodes, 0);
  for (std::int64_t e : pairs.local) {
    if (e >= 0)
      ++pairs.lengths[e];
  }
  pairs.global.assign(pairs.episodes, -1);
  for (std::int64_t e = 0; e < pairs.episodes; ++e) {
    const std::int64_t length = pairs.lengths[e];
    if (length == 0)
      continue;
    EpisodeGaps& gaps = pairs.gaps[e];
    gaps.pairs = length;
    const bool has_gap = gaps.missing_actions > 0 || gaps.unpaired_actions > 0;
    if (has_gap) {
      gaps.dropped = episodes().drop_with_gaps;
      report.gap_episodes.push_back(gaps);
    }
    if (length < episodes().min_length) {
      report.dropped_short_episodes += length;
      continue;
    }
    if (has_gap && episodes().drop_with_gaps) {
      report.dropped_gap_episodes += length;
      continue;
    }
    pairs.global[e] = next_episode++;
    report.episode_lengths.push_back(length);
    report.kept_episodes.push_back({e, gaps.start, gaps.end});
  }
}

}  // namespace adr_imitation::ingest::detail
