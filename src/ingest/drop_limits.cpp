#include "adr_imitation/ingest/drop_limits.h"

#include <cstdio>

namespace adr_imitation::ingest {

namespace {

std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f%%", 100.0 * fraction);
  return text;
}

std::string short_number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

std::int64_t dropped(const BagReport& report, PairStatus status) {
  return report.dropped[static_cast<int>(status)];
}

}  // namespace

std::string drop_reasons(const BagReport& report, bool with_episodes) {
  std::string reasons;
  auto add = [&](const std::string& name, std::int64_t count) {
    if (count > 0)
      reasons += (reasons.empty() ? "" : ", ") + name + " " + std::to_string(count);
  };
  for (int r = 1; r < static_cast<int>(PairStatus::kCount); ++r)
    add(pair_status_name(static_cast<PairStatus>(r)), report.dropped[r]);
  add("no_episode_return", report.dropped_no_episode_return);
  if (with_episodes) {
    add("short_episodes", report.dropped_short_episodes);
    add("gap_episodes", report.dropped_gap_episodes);
  }
  return reasons;
}

bool dropped_for_timing(const BagReport& report) {
  return dropped(report, PairStatus::kBeforeFirstObservation) > 0 ||
         dropped(report, PairStatus::kSlopExceeded) > 0 ||
         dropped(report, PairStatus::kNonMonotonic) > 0;
}

std::string check_bag_drops(const std::string& prefix, const BagReport& report,
                            double max_dropped_fraction) {
  const std::int64_t action_count = report.actions;
  const std::int64_t total = report.total_dropped();
  std::string first_problems;
  for (const auto& problem : report.problems)
    first_problems += "; first mismatch: " + problem;
  const std::string hint =
      dropped_for_timing(report)
          ? "; check the topics' stamps, max_slop and time offsets in the data spec"
          : "";
  if (total >= action_count || report.episode_lengths.empty())
    return prefix + ": all " + std::to_string(action_count) + " pairs dropped (" +
           drop_reasons(report, true) + ")" + first_problems + hint;
  const double fraction = static_cast<double>(total) / static_cast<double>(action_count);
  if (fraction > max_dropped_fraction)
    return prefix + ": " + std::to_string(total) + " of " + std::to_string(action_count) +
           " pairs dropped (" + percent(fraction) + ": " + drop_reasons(report, false) +
           "), more than max_dropped_fraction " + short_number(max_dropped_fraction) +
           first_problems;
  return "";
}

std::string check_overall_drops(const IngestionReport& report, double max_dropped_fraction) {
  const std::int64_t actions = report.actions();
  const std::int64_t total = report.dropped();
  if (actions == 0 ||
      static_cast<double>(total) / static_cast<double>(actions) <= max_dropped_fraction)
    return "";
  return "overall " + std::to_string(total) + " of " + std::to_string(actions) +
         " pairs dropped (" + percent(static_cast<double>(total) / actions) +
         "), more than max_dropped_fraction " + short_number(max_dropped_fraction);
}

}  // namespace adr_imitation::ingest
