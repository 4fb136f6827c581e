// The limits on dropped pairs of an ingestion and their errors: a bag that lost all its pairs,
// or more than max_dropped_fraction of them, and the same fraction over all bags. The error
// says why the pairs were dropped and what to check: the first values a data-spec source could
// not select (its topic, type, the length found and the one the spec asks for), and the
// stamps / max_slop / time-offset hint only when pairs were dropped for their timing.
#pragma once

#include <string>

#include "adr_imitation/ingest/bag_ingest.h"

namespace adr_imitation::ingest {

/// "slop_exceeded 3, no_episode_return 2": the bag's dropped pairs by reason (reasons with none
/// left out), with `with_episodes` also its left-out episodes ("short_episodes 4").
std::string drop_reasons(const BagReport& report, bool with_episodes);

/// True when some of the bag's pairs were dropped for their timing: before_first_observation,
/// slop_exceeded or non_monotonic_stamps.
bool dropped_for_timing(const BagReport& report);

/// The drop rule of one bag, whose error starts with `prefix` ("bag 'a.bag'"): "" when it kept
/// pairs and dropped at most `max_dropped_fraction` of its actions, otherwise
///   "bag 'a.bag': all 673 pairs dropped (wrong_dimension 673); first mismatch: bag 'a.bag',
///    topic '/obs': message 0 (t=1.000000): adr_imitation/Observation message has 17 values;
///    the data spec's dim is 11"
///   "bag 'a.bag': all 10 pairs dropped (slop_exceeded 10); check the topics' stamps, max_slop
///    and time offsets in the data spec"
///   "bag 'a.bag': 6 of 20 pairs dropped (30.0%: non_finite 6), more than max_dropped_fraction
///    0.1"
/// (each first mismatch of report.problems is appended; the hint only with dropped_for_timing()).
std::string check_bag_drops(const std::string& prefix, const BagReport& report,
                            double max_dropped_fraction);

/// The same rule over every bag of `report`: "" or "overall 30 of 200 pairs dropped (15.0%),
/// more than max_dropped_fraction 0.1".
std::string check_overall_drops(const IngestionReport& report, double max_dropped_fraction);

}  // namespace adr_imitation::ingest
