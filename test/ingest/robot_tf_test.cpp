// tf sources in a recorded mobile base bag (robot_bags.h): a tf slower than max_slop, a gap in
// the tf longer than max_slop, a tree that is not connected and a frame that never appears, each
// with its exact message; a tf source has no time_offset, in the data spec or its normal form.
#include <gtest/gtest.h>
#include <rosbag/bag.h>

#include <cstddef>
#include <string>
#include <vector>

#include "adr_imitation/ingest/bag_ingest.h"
#include "adr_imitation/ingest/data_spec.h"
#include "robot_bags.h"

namespace adr_imitation::ingest {
namespace {

using robot_bags::command_time;
using robot_bags::dropped;
using robot_bags::expected_laser_in_odom;
using robot_bags::expected_mobile_base;
using robot_bags::kCommands;
using robot_bags::kMobileBaseSpec;
using robot_bags::MobileBase;
using robot_bags::parse_ok;
using robot_bags::RobotTypes;
using robot_bags::spec_error;
using robot_bags::write_mobile_base;

// A tf at 10 Hz: an action up to 0.1 s after its newest transform. With max_slop 0.05 those
// more than 0.05 s after it are refused, as a 10 Hz message source's would be (and as the server
// refuses them, live, before the next transform arrives); a max_slop of the tf's period pairs
// them all, interpolated.
TEST_F(RobotTypes, ASlowTfPairsWithinMaxSlopOfItsNewestTransform) {
  MobileBase options;
  options.tf_period_ms = 100;
  write_mobile_base(path("slow_tf.bag"), options);
  DataSpec spec = parse_ok(kMobileBaseSpec);
  spec.max_dropped_fraction = 0.6;
  const IngestionResult strict = ingest_bags(spec, {path("slow_tf.bag")}, {});
  ASSERT_TRUE(strict.ok) << strict.error;
  // the odd commands (100.05 s + 2..6 ms, ...) are 52..56 ms after a transform; command 9 pairs
  // with the NaN scan first
  EXPECT_EQ(dropped(strict.report.bags[0], PairStatus::kNoTransform), 9);
  EXPECT_EQ(dropped(strict.report.bags[0], PairStatus::kNonFinite), 1);
  EXPECT_EQ(strict.report.bags[0].problems[0],
            "bag '" + path("slow_tf.bag") +
                "', tf source 'odom' <- 'laser': no transform for 10 of 20 action times (first at "
                "t=100.054000: transform 'odom' -> 'base_link': the newest at or before this "
                "time is at t=100.000000, 0.054 s earlier (more than max_slop 0.05))");

  spec.max_slop = 0.1;
  const IngestionResult result = ingest_bags(spec, {path("slow_tf.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_EQ(result.report.bags[0].pairs, kCommands - 1);
  EXPECT_TRUE(result.report.bags[0].problems.empty());
  // command 3 at 100.153 s: base_link 53% of the way from the tf at 100.1 s (x 0.2, y 0.2,
  // yaw 0.7) to the one at 100.2 s (x 0.45, y 0.3, yaw 0.9): x 0.3325, y 0.253, yaw 0.806
  const double command3[4] = {0.47097801158867902,  // 0.3325 + 0.2 cos(0.806)
                              0.39730467874066211,  // 0.253 + 0.2 sin(0.806)
                              0.78704244721711503,  // sin(0.906)
                              0.6168988460667556};  // cos(0.906)
  for (int r = 0; r < 4; ++r)
    EXPECT_NEAR(result.dataset.observations(16 + r, 3), command3[r], 1e-12);
  int column = 0;
  for (int k = 0; k < kCommands; ++k) {
    if (k == 9)
      continue;
    const std::vector<double> expected = expected_mobile_base(k, options);
    for (int r = 0; r < 20; ++r)
      EXPECT_NEAR(result.dataset.observations(r, column), expected[r], 1e-12) << k << ", " << r;
    ++column;
  }
}

// ---- tf faults ----

TEST_F(RobotTypes, ATfGapLongerThanMaxSlopDropsItsActionsAsNoTransform) {
  // odom -> base_link at 50 Hz with nothing between 100.3 s and 100.7 s
  MobileBase options;
  options.tf_period_ms = 20;
  options.tf_gap_from = 100300;
  options.tf_gap_to = 100700;
  write_mobile_base(path("gap.bag"), options);
  DataSpec spec = parse_ok(kMobileBaseSpec);
  spec.max_dropped_fraction = 0.5;
  const IngestionResult result = ingest_bags(spec, {path("gap.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  const BagReport& bag = result.report.bags[0];
  // commands 7..13 (100.356 s .. 100.653 s) are more than max_slop after the last transform
  // before the gap; command 6 (100.304 s) is 4 ms after it, command 14 (100.705 s) after the
  // gap. Command 9 pairs with the NaN scan, the source before the tf source: non_finite.
  EXPECT_EQ(dropped(bag, PairStatus::kNoTransform), 6);
  EXPECT_EQ(dropped(bag, PairStatus::kNonFinite), 1);
  EXPECT_EQ(bag.pairs, kCommands - 7);
  ASSERT_EQ(bag.problems.size(), 1u);
  EXPECT_EQ(bag.problems[0], "bag '" + path("gap.bag") +
                                 "', tf source 'odom' <- 'laser': no transform for 7 of 20 "
                                 "action times (first at t=100.356000: transform 'odom' -> "
                                 "'base_link': the newest at or before this time is at "
                                 "t=100.300000, 0.056 s earlier (more than max_slop 0.05))");
  EXPECT_NE(result.report.to_text().find("non_finite 1, wrong_dimension 0, non_monotonic_stamps "
                                         "0, no_transform 6"),
            std::string::npos)
      << result.report.to_text();
  EXPECT_NE(result.report.to_text().find("first mismatch: " + bag.problems[0]), std::string::npos);
  // the pairs around the gap hold the transform interpolated as before
  // (command 6 between the transforms at 100.3 s and 100.7 s)
  const std::vector<double> before = expected_laser_in_odom(command_time(6), options);
  const std::vector<double> after = expected_laser_in_odom(command_time(14), options);
  for (int r = 0; r < 4; ++r) {
    EXPECT_NEAR(result.dataset.observations(16 + r, 6), before[r], 1e-12);
    EXPECT_NEAR(result.dataset.observations(16 + r, 7), after[r], 1e-12);
  }
  // the default max_dropped_fraction refuses the bag, naming the frames
  const IngestionResult refused = ingest_bags(parse_ok(kMobileBaseSpec), {path("gap.bag")}, {});
  EXPECT_EQ(refused.error, "bag '" + path("gap.bag") +
                               "': 7 of 20 pairs dropped (35.0%: non_finite 1, no_transform 6), "
                               "more than "
                               "max_dropped_fraction 0.1; first mismatch: " +
                               bag.problems[0]);
}

TEST_F(RobotTypes, ATfTreeThatIsNotConnectedDropsEveryPair) {
  MobileBase options;
  options.laser_parent = "base_laser";  // not attached to base_link
  write_mobile_base(path("apart.bag"), options);
  const IngestionResult result = ingest_bags(parse_ok(kMobileBaseSpec), {path("apart.bag")}, {});
  ASSERT_FALSE(result.ok);
  const BagReport& bag = result.report.bags[0];
  // command 9 pairs with the NaN scan first
  EXPECT_EQ(dropped(bag, PairStatus::kNoTransform), kCommands - 1);
  EXPECT_EQ(dropped(bag, PairStatus::kNonFinite), 1);
  const std::string problem =
      "bag '" + path("apart.bag") +
      "', tf source 'odom' <- 'laser': no transform for 20 of 20 action times (first at "
      "t=100.002000: Could not find a connection between 'odom' and 'laser' because they are "
      "not part of the same tree.Tf has two or more unconnected trees.)";
  ASSERT_EQ(bag.problems.size(), 1u);
  EXPECT_EQ(bag.problems[0], problem);
  EXPECT_EQ(
      result.error,
      "bag '" + path("apart.bag") +
          "': all 20 pairs dropped (non_finite 1, no_transform 19); first mismatch: " + problem);
}

TEST_F(RobotTypes, AFrameThatNeverAppearsDropsEveryPairAndIsNamed) {
  write_mobile_base(path("base.bag"));
  std::string text = kMobileBaseSpec;
  text.replace(text.find("source_frame: laser"), 19, "source_frame: camera");
  const IngestionResult result = ingest_bags(parse_ok(text), {path("base.bag")}, {});
  ASSERT_FALSE(result.ok);
  const std::string problem =
      "bag '" + path("base.bag") +
      "', tf source 'odom' <- 'camera': no transform for 20 of 20 action times (first at "
      "t=100.002000: \"camera\" passed to lookupTransform argument source_frame does not exist. )";
  ASSERT_EQ(result.report.bags[0].problems.size(), 1u);
  EXPECT_EQ(result.report.bags[0].problems[0], problem);
  EXPECT_EQ(
      result.error,
      "bag '" + path("base.bag") +
          "': all 20 pairs dropped (non_finite 1, no_transform 19); first mismatch: " + problem);
}

// A tf source has no time_offset (nor stamp): its transforms carry their own stamps, and its
// normal form has neither key.
TEST_F(RobotTypes, ATfSourceHasNoTimeOffset) {
  std::string text = kMobileBaseSpec;
  text.replace(text.find("orientation: yaw}\naction"), 17, "orientation: yaw, time_offset: 0.02}");
  EXPECT_EQ(spec_error(text),
            "data spec: observation[3].time_offset: not for a tf source (its transforms carry "
            "their own stamps)");
  // the stored spec of a bag with a tf source reads back
  write_mobile_base(path("base.bag"));
  const IngestionResult result = ingest_bags(parse_ok(kMobileBaseSpec), {path("base.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  const std::string normal = to_yaml(result.resolved_spec);
  const std::size_t tf = normal.find("  - topic: \"/tf\"\n");
  ASSERT_NE(tf, std::string::npos);
  EXPECT_EQ(normal.substr(tf, normal.find("action:") - tf),
            "  - topic: \"/tf\"\n"
            "    type: tf2_msgs/TFMessage\n"
            "    fields: [\"translation.x\", \"translation.y\", \"rotation\"]\n"
            "    target_frame: \"odom\"\n"
            "    source_frame: \"laser\"\n"
            "    orientation: yaw\n");
  const DataSpecResult stored = parse_data_spec(normal);
  ASSERT_TRUE(stored.ok) << stored.error;
  EXPECT_EQ(to_yaml(stored.spec), normal);
}

}  // namespace
}  // namespace adr_imitation::ingest
