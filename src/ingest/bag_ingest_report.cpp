// The validation report: per-bag and total counts, the report's text (topics, drops by reason,
// episodes with gaps, value ranges, constant dimensions, warnings) and the metrics stored in
// the model file.
#include <algorithm>
#include <cstdio>
#include <sstream>

#include "bag_ingest_state.h"

namespace adr_imitation::ingest {

namespace detail {

std::string describe_gaps(const EpisodeGaps& gaps) {
  char text[256];
  std::snprintf(text, sizeof(text),
                "episode %lld (t %.3f-%.3f, %lld pairs): ", static_cast<long long>(gaps.episode),
                gaps.start, gaps.end, static_cast<long long>(gaps.pairs));
  std::string out = text;
  if (gaps.missing_actions > 0) {
    std::snprintf(text, sizeof(text), "%lld actions missing (longest gap %.3f s, ending at t %.3f)",
                  static_cast<long long>(gaps.missing_actions), gaps.longest_gap,
                  gaps.longest_gap_at);
    out += text;
  }
  if (gaps.unpaired_actions > 0)
    out += std::string(gaps.missing_actions > 0 ? ", " : "") +
           std::to_string(gaps.unpaired_actions) +
           " actions without an observation within max_slop";
  if (gaps.dropped)
    out += "; dropped";
  return out;
}

}  // namespace detail

namespace {

constexpr int kReasons = static_cast<int>(PairStatus::kCount);

std::string short_number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f%%", 100.0 * fraction);
  return text;
}

void append_ranges(std::ostringstream& out, const std::vector<std::string>& names,
                   const Eigen::VectorXd& low, const Eigen::VectorXd& high,
                   const std::vector<int>& constant) {
  for (Eigen::Index i = 0; i < low.size(); ++i) {
    const bool is_constant = std::find(constant.begin(), constant.end(), i) != constant.end();
    char line[256];
    std::snprintf(line, sizeof(line), "    [%2ld] %-40s min %12.6g  max %12.6g%s\n",
                  static_cast<long>(i),
                  i < static_cast<Eigen::Index>(names.size()) ? names[i].c_str() : "?", low[i],
                  high[i], is_constant ? "  CONSTANT" : "");
    out << line;
  }
}

}  // namespace

std::int64_t BagReport::total_dropped() const {
  std::int64_t total = dropped_no_episode_return;
  for (int r = 1; r < kReasons; ++r)
    total += dropped[r];
  return total;
}

std::int64_t IngestionReport::messages() const {
  std::int64_t total = 0;
  for (const BagReport& bag : bags) {
    for (const TopicReport& topic : bag.topics)
      total += topic.messages;
  }
  return total;
}

std::int64_t IngestionReport::actions() const {
  std::int64_t total = 0;
  for (const BagReport& bag : bags)
    total += bag.actions;
  return total;
}

std::int64_t IngestionReport::pairs() const {
  std::int64_t total = 0;
  for (const BagReport& bag : bags)
    total += bag.pairs;
  return total;
}

std::int64_t IngestionReport::dropped() const {
  std::int64_t total = 0;
  for (const BagReport& bag : bags)
    total += bag.total_dropped();
  return total;
}

std::string IngestionReport::to_text() const {
  std::ostringstream out;
  out << "ingestion report\n";
  for (const BagReport& bag : bags) {
    out << "bag " << bag.path << " ("
        << (bag.source == core::Source::kDemonstration ? "demonstration" : "suboptimal") << ")\n";
    for (const TopicReport& topic : bag.topics) {
      out << "  topic " << topic.topic << " [" << topic.type << "]: " << topic.messages
          << " messages";
      if (topic.non_monotonic > 0)
        out << ", " << topic.non_monotonic << " skipped (non-monotonic stamps)";
      out << "\n";
    }
    out << "  actions " << bag.actions << ", pairs " << bag.pairs << ", dropped "
        << bag.total_dropped();
    for (int r = 1; r < kReasons; ++r)
      out << (r == 1 ? " (" : ", ") << pair_status_name(static_cast<PairStatus>(r)) << " "
          << bag.dropped[r];
    out << ", no_episode_return " << bag.dropped_no_episode_return << ")";
    if (bag.dropped_short_episodes > 0)
      out << "; " << bag.dropped_short_episodes << " pairs in episodes below min_length";
    if (bag.dropped_gap_episodes > 0)
      out << "; " << bag.dropped_gap_episodes << " pairs in episodes with gaps (drop_with_gaps)";
    if (bag.repeated_answers > 0)
      out << "\n  repeated answers " << bag.repeated_answers
          << " (actions answering an observation already paired; not paired)";
    if (!bag.gap_episodes.empty()) {
      out << "\n  episodes with gaps " << bag.gap_episodes.size() << " (median action interval "
          << short_number(bag.median_action_interval) << " s):";
      for (std::size_t i = 0; i < bag.gap_episodes.size() && i < 20; ++i)
        out << "\n    " << detail::describe_gaps(bag.gap_episodes[i]);
      if (bag.gap_episodes.size() > 20)
        out << "\n    ... " << bag.gap_episodes.size() - 20 << " more";
    }
    for (const auto& problem : bag.problems)
      out << "\n  first mismatch: " << problem;
    if (!bag.first_absurd.empty())
      out << "\n  first absurd value: " << bag.first_absurd;
    out << "\n  episodes " << bag.episode_lengths.size() << ", lengths";
    for (std::size_t i = 0; i < bag.episode_lengths.size() && i < 50; ++i)
      out << " " << bag.episode_lengths[i];
    if (bag.episode_lengths.size() > 50)
      out << " ...";
    out << "\n";
  }
  const std::int64_t total_actions = actions();
  out << "total: " << bags.size() << " bags, " << messages() << " messages, " << total_actions
      << " actions, " << pairs() << " pairs (demonstration " << summary.demonstration_samples
      << ", suboptimal " << summary.suboptimal_samples << "), dropped " << dropped() << " ("
      << percent(total_actions > 0 ? static_cast<double>(dropped()) / total_actions : 0.0) << ")\n";
  out << "episodes: " << summary.episodes << " (demonstration " << summary.demonstration_episodes
      << ")";
  if (summary.has_rewards)
    out << ", mean return demonstration " << summary.mean_demonstration_return << ", suboptimal "
        << summary.mean_suboptimal_return;
  out << "\n";
  char timing[64];
  std::snprintf(timing, sizeof(timing), "ingestion time: %.3f s\n", seconds);
  out << timing;
  if (summary.samples > 0) {
    out << "observation ranges (" << summary.observation_min.size() << " dimensions):\n";
    append_ranges(out, observation_names, summary.observation_min, summary.observation_max,
                  constant_observations);
    out << "action ranges (" << summary.action_min.size() << " dimensions):\n";
    append_ranges(out, action_names, summary.action_min, summary.action_max, constant_actions);
  }
  out << "constant dimensions: ";
  if (constant_observations.empty() && constant_actions.empty())
    out << "none";
  for (int i : constant_observations)
    out << "observation[" << i << "] ";
  for (int i : constant_actions)
    out << "action[" << i << "] ";
  out << "\n";
  for (const std::string& warning : warnings)
    out << "warning: " << warning << "\n";
  for (const std::string& note : notes)
    out << "note: " << note << "\n";
  return out.str();
}

core::Metrics IngestionReport::metrics() const {
  core::Metrics out;
  out.emplace_back("ingest_bags", static_cast<double>(bags.size()));
  out.emplace_back("ingest_messages", static_cast<double>(messages()));
  out.emplace_back("ingest_actions", static_cast<double>(actions()));
  out.emplace_back("ingest_pairs", static_cast<double>(pairs()));
  out.emplace_back("ingest_dropped", static_cast<double>(dropped()));
  for (int r = 1; r < kReasons; ++r) {
    std::int64_t total = 0;
    for (const BagReport& bag : bags)
      total += bag.dropped[r];
    out.emplace_back(std::string("ingest_dropped_") + pair_status_name(static_cast<PairStatus>(r)),
                     static_cast<double>(total));
  }
  std::int64_t no_return = 0;
  for (const BagReport& bag : bags)
    no_return += bag.dropped_no_episode_return;
  out.emplace_back("ingest_dropped_no_episode_return", static_cast<double>(no_return));
  std::int64_t repeated = 0, gap_episodes = 0, gap_pairs = 0;
  for (const BagReport& bag : bags) {
    repeated += bag.repeated_answers;
    gap_episodes += static_cast<std::int64_t>(bag.gap_episodes.size());
    gap_pairs += bag.dropped_gap_episodes;
  }
  out.emplace_back("ingest_repeated_answers", static_cast<double>(repeated));
  out.emplace_back("ingest_gap_episodes", static_cast<double>(gap_episodes));
  out.emplace_back("ingest_dropped_gap_episodes", static_cast<double>(gap_pairs));
  out.emplace_back("ingest_episodes", static_cast<double>(summary.episodes));
  out.emplace_back("ingest_constant_dimensions",
                   static_cast<double>(constant_observations.size() + constant_actions.size()));
  out.emplace_back("ingest_seconds", seconds);
  return out;
}

}  // namespace adr_imitation::ingest
