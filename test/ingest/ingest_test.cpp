// Bag ingestion: collected sim bags, hand-written bags with two observation topics at different
// rates (pairing checked against a hand computation and a brute-force one), one test per fault
// with its exact message, truncated and byte-corrupted bags (never a crash), the live composer
// and the bag check. The data spec's parser is tested in data_spec_test.cpp.
#include <adr_imitation/Action.h>
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <std_msgs/Float64.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "../common/process.h"
#include "adr_imitation/ingest/bag_check.h"
#include "adr_imitation/ingest/bag_ingest.h"
#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/observation_composer.h"
#include "test_bags.h"

namespace adr_imitation::ingest {
namespace {

using adr_imitation::test_support::run;

using adr_imitation::test_support::read_bytes;

using test_bags::action;
using test_bags::observation;
using test_bags::write_bytes;
using test_bags::write_simple_bag;

class Ingest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/adr_ingest_test_XXXXXX";
    dir_ = mkdtemp(pattern);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

TEST_F(Ingest, CollectedSimBagsWithDefaultSpec) {
  std::string output;
  ASSERT_EQ(run(std::string(COLLECT_BIN) +
                    " --task pendulum --behaviour expert --episodes 2 --seed 3 "
                    "--max-episode-steps 30 --output " +
                    path("demo.bag"),
                output),
            0)
      << output;
  ASSERT_EQ(run(std::string(COLLECT_BIN) +
                    " --task pendulum --behaviour random --episodes 3 --seed 9 "
                    "--max-episode-steps 20 --output " +
                    path("sub.bag"),
                output),
            0)
      << output;
  const IngestionResult result =
      ingest_bags(default_data_spec(), {path("demo.bag")}, {path("sub.bag")});
  ASSERT_TRUE(result.ok) << result.error;
  const core::Dataset& d = result.dataset;
  EXPECT_EQ(d.size(), 2 * 30 + 3 * 20);
  EXPECT_EQ(d.action_dim(), 1);
  EXPECT_EQ(d.indices_of(core::Source::kDemonstration).size(), 60u);
  EXPECT_EQ(result.report.summary.episodes, 5);
  EXPECT_EQ(result.report.bags[0].episode_lengths, (std::vector<std::int64_t>{30, 30}));
  EXPECT_EQ(result.report.bags[1].episode_lengths, (std::vector<std::int64_t>{20, 20, 20}));
  EXPECT_EQ(result.report.dropped(), 0);
  ASSERT_TRUE(d.has_rewards());
  // the per-episode sums of the rewards are the EpisodeResult returns
  rosbag::Bag bag(path("sub.bag"));
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{"/adr/episode_result"}));
  std::vector<double> returns;
  for (const auto& m : view)
    returns.push_back(m.instantiate<adr_imitation::EpisodeResult>()->episode_return);
  const auto sums = core::episode_returns(d);
  ASSERT_EQ(sums.size(), 5u);
  for (int e = 0; e < 3; ++e)
    EXPECT_NEAR(sums[2 + e].second, returns[e], 1e-9);
  // the resolved spec fixes the observation and action dims; it parses back to the same
  const DataSpecResult again = parse_data_spec(to_yaml(result.resolved_spec));
  ASSERT_TRUE(again.ok) << again.error;
  EXPECT_EQ(again.spec.observation[0].dim, d.observation_dim());
  EXPECT_EQ(again.spec.action.dim, 1);
  EXPECT_EQ(to_yaml(again.spec), to_yaml(result.resolved_spec));
  EXPECT_NE(result.report.to_text().find("pairs 60"), std::string::npos);
}

// two observation sources at different rates; actions as Float64MultiArray (receive time)
TEST_F(Ingest, PairingMatchesHandComputation) {
  {
    rosbag::Bag bag(path("two.bag"), rosbag::bagmode::Write);
    for (double t : {10.00, 10.10, 10.20, 10.30}) {
      sensor_msgs::JointState js;
      js.header.stamp = ros::Time(t);
      js.name = {"other", "hinge"};
      js.position = {99.0, t * 10};
      js.velocity = {98.0, -t};
      bag.write("/joint_states", ros::Time(t + 0.001), js);
    }
    for (double t : {10.05, 10.25}) {
      geometry_msgs::PoseStamped pose;
      pose.header.stamp = ros::Time(t);
      pose.pose.position.x = t;
      pose.pose.orientation.w = 1.0;
      bag.write("/pose", ros::Time(t + 0.002), pose);
    }
    for (double t : {10.02, 10.12, 10.26, 10.31, 10.50}) {
      std_msgs::Float64MultiArray command;
      command.data = std::vector<double>{t, -t};
      bag.write("/command", ros::Time(t), command);
    }
  }
  const DataSpecResult parsed = parse_data_spec(R"(
observation:
  - {topic: /joint_states, type: sensor_msgs/JointState, joints: [hinge], fields: [position, velocity]}
  - {topic: /pose, type: geometry_msgs/PoseStamped, fields: [position.x, orientation.w]}
action: {topic: /command, type: std_msgs/Float64MultiArray}
max_slop: 0.1
max_dropped_fraction: 0.5
)");
  ASSERT_TRUE(parsed.ok) << parsed.error;
  const IngestionResult result = ingest_bags(parsed.spec, {path("two.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  // by hand: 10.02 has no pose yet; 10.12 -> js 10.10, pose 10.05; 10.26 -> js 10.20,
  // pose 10.25; 10.31 -> js 10.30, pose 10.25; 10.50 -> js 10.30 is 0.2 s old
  const core::Dataset& d = result.dataset;
  ASSERT_EQ(d.size(), 3);
  ASSERT_EQ(d.observation_dim(), 4);
  const double expected[3][4] = {
      {101.0, -10.10, 10.05, 1.0}, {102.0, -10.20, 10.25, 1.0}, {103.0, -10.30, 10.25, 1.0}};
  const double actions[3] = {10.12, 10.26, 10.31};
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(d.observations(k, i), expected[i][k], 1e-9) << i << "," << k;
    EXPECT_NEAR(d.actions(0, i), actions[i], 1e-9);
    EXPECT_NEAR(d.actions(1, i), -actions[i], 1e-9);
  }
  const BagReport& bag = result.report.bags[0];
  EXPECT_EQ(bag.dropped[static_cast<int>(PairStatus::kBeforeFirstObservation)], 1);
  EXPECT_EQ(bag.dropped[static_cast<int>(PairStatus::kSlopExceeded)], 1);
  EXPECT_EQ(bag.episode_lengths, (std::vector<std::int64_t>{3}));
  EXPECT_FALSE(d.has_rewards());
  EXPECT_EQ(result.report.observation_names[0], "/joint_states:hinge.position");
  EXPECT_EQ(result.report.observation_names[3], "/pose:orientation.w");
}

// one absurd value refuses the run (a unit or driver error), and the error says where it is
TEST_F(Ingest, AnAbsurdValueIsNamedWithItsBagTopicTimeAndField) {
  {
    rosbag::Bag bag(path("absurd.bag"), rosbag::bagmode::Write);
    for (int k = 0; k < 30; ++k) {
      const double t = 1.0 + 0.02 * k;
      bag.write("/adr/observation", ros::Time(t),
                observation(t, {0.1 * k, k == 17 ? 1e30 : 1.0, -0.5}));
      bag.write("/adr/action", ros::Time(t), action(t, {0.1}));
    }
    adr_imitation::EpisodeResult result;
    result.header.stamp = ros::Time(2.0);
    result.length = 30;
    bag.write("/adr/episode_result", ros::Time(2.0), result);
  }
  const IngestionResult r = ingest_bags(default_data_spec(), {path("absurd.bag")}, {});
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("\n  at bag '" + path("absurd.bag") +
                         "', topic '/adr/observation': message 17 (t=1.340000): value 1e+30 in "
                         "/adr/observation:data[1] (above the absurd-magnitude limit; the run is "
                         "refused)"),
            std::string::npos)
      << r.error;
}

// a bag as `rosbag record` writes it: every receive time lags its stamp, the episode marker's
// by more than the next episode's first actions; episodes split at the marker's header stamp
TEST_F(Ingest, EpisodesSplitAtTheMarkersHeaderStampNotItsReceiveTime) {
  {
    rosbag::Bag bag(path("recorded.bag"), rosbag::bagmode::Write);
    double t = 1.0;
    for (int episode = 0; episode < 3; ++episode) {
      for (int k = 0; k < 10; ++k, t += 0.02) {
        bag.write("/adr/observation", ros::Time(t + 0.004), observation(t, {0.1 * k, 1.0, 0.0}));
        bag.write("/adr/action", ros::Time(t + 0.006), action(t, {0.1}));
      }
      adr_imitation::EpisodeResult result;
      result.header.stamp = ros::Time(t - 0.01);  // after the episode's last step
      result.episode_return = -1.0 - episode;
      result.length = 10;
      // received 0.07 s late: after the next episode's first three actions
      bag.write("/adr/episode_result", ros::Time(t + 0.05), result);
    }
  }
  const IngestionResult by_stamp = ingest_bags(default_data_spec(), {path("recorded.bag")}, {});
  ASSERT_TRUE(by_stamp.ok) << by_stamp.error;
  EXPECT_EQ(by_stamp.report.bags[0].episode_lengths, (std::vector<std::int64_t>{10, 10, 10}));
  // the old placement, on request: the first actions of each episode land in the previous one
  DataSpec receive = default_data_spec();
  receive.episodes.stamp = StampSource::kReceive;
  const IngestionResult by_receive = ingest_bags(receive, {path("recorded.bag")}, {});
  ASSERT_TRUE(by_receive.ok) << by_receive.error;
  EXPECT_EQ(by_receive.report.bags[0].episode_lengths, (std::vector<std::int64_t>{13, 10, 7}));
  EXPECT_EQ(parse_data_spec("observation:\n  - {topic: /o, type: adr_imitation/Observation}\n"
                            "action: {topic: /a, type: adr_imitation/Action}\n"
                            "episodes: {split: topic, topic: /e, stamp: now}\n")
                .error,
            "data spec: episodes.stamp: must be 'header' or 'receive', got 'now'");
}

// A slow policy in lockstep under sim time: the simulator publishes the unanswered observation
// again (same stamp) and the policy answers every copy at the same frozen time. Only the first
// answer, the one the simulator applied, is paired; every_answer pairs them all.
TEST_F(Ingest, ARepeatedObservationIsPairedWithItsFirstAnswerOnly) {
  {
    rosbag::Bag bag(path("repeated.bag"), rosbag::bagmode::Write);
    double t = 1.0;
    for (int episode = 0; episode < 3; ++episode) {
      for (int k = 0; k < 10; ++k, t += 0.02) {
        const int copies = episode == 0 && k == 4 ? 3 : 1;
        for (int copy = 0; copy < copies; ++copy) {
          // received later each time, as `rosbag record` receives them
          bag.write("/adr/observation", ros::Time(t + 0.003 + 0.0001 * copy),
                    observation(t, {0.1 * k, 1.0, 0.0}));
          bag.write("/adr/action", ros::Time(t + 0.005 + 0.0001 * copy),
                    action(t, {0.1 * (copy + 1)}));
        }
      }
      adr_imitation::EpisodeResult result;
      result.header.stamp = ros::Time(t - 0.01);
      result.episode_return = -1.0;
      result.length = 10;
      bag.write("/adr/episode_result", ros::Time(t + 0.002), result);
    }
  }
  const IngestionResult first = ingest_bags(default_data_spec(), {path("repeated.bag")}, {});
  ASSERT_TRUE(first.ok) << first.error;
  EXPECT_EQ(first.report.bags[0].episode_lengths, (std::vector<std::int64_t>{10, 10, 10}));
  EXPECT_EQ(first.report.bags[0].repeated_answers, 2);
  EXPECT_EQ(first.report.bags[0].total_dropped(), 0);
  EXPECT_DOUBLE_EQ(first.dataset.actions(0, 4), 0.1);  // the first answer
  EXPECT_DOUBLE_EQ(first.dataset.actions(0, 5), 0.1);
  EXPECT_NE(first.report.to_text().find("repeated answers 2 (actions answering an observation "
                                        "already paired; not paired)"),
            std::string::npos);

  DataSpec every = default_data_spec();
  every.repeated_observation = RepeatedObservation::kEveryAnswer;
  const IngestionResult all = ingest_bags(every, {path("repeated.bag")}, {});
  ASSERT_TRUE(all.ok) << all.error;
  EXPECT_EQ(all.report.bags[0].episode_lengths, (std::vector<std::int64_t>{12, 10, 10}));
  EXPECT_EQ(parse_data_spec("observation:\n  - {topic: /o, type: adr_imitation/Observation}\n"
                            "action: {topic: /a, type: adr_imitation/Action}\n"
                            "repeated_observation: last_answer\n")
                .error,
            "data spec: repeated_observation: must be first_answer or every_answer, got "
            "'last_answer'");
}

// Gaps as a recorder makes them: five actions lost in the middle of one episode (a queue
// overflow), three actions whose observations were lost in another. Both are reported per
// episode with a warning; drop_with_gaps leaves those episodes out.
TEST_F(Ingest, GapsInsideEpisodesAreReportedPerEpisodeAndCanBeDropped) {
  {
    rosbag::Bag bag(path("gaps.bag"), rosbag::bagmode::Write);
    double t = 2.0;
    for (int episode = 0; episode < 3; ++episode) {
      for (int k = 0; k < 50; ++k, t += 0.02) {
        const bool observation_lost = episode == 2 && k >= 10 && k < 15;
        const bool action_lost = episode == 1 && k >= 20 && k < 25;
        if (!observation_lost)
          bag.write("/adr/observation", ros::Time(t + 0.004), observation(t, {0.01 * k, 1.0, 0}));
        if (!action_lost)
          bag.write("/adr/action", ros::Time(t + 0.007), action(t, {0.1}));
      }
      adr_imitation::EpisodeResult result;
      result.header.stamp = ros::Time(t - 0.01);
      result.episode_return = -2.0;
      result.length = 50;
      bag.write("/adr/episode_result", ros::Time(t + 0.03), result);
    }
  }
  const IngestionResult kept = ingest_bags(default_data_spec(), {path("gaps.bag")}, {});
  ASSERT_TRUE(kept.ok) << kept.error;
  const BagReport& bag = kept.report.bags[0];
  // episode 2: actions 10..14 pair with the observation of step 9, 0.02..0.10 s old; the last
  // three are older than max_slop 0.05
  EXPECT_EQ(bag.episode_lengths, (std::vector<std::int64_t>{50, 45, 47}));
  EXPECT_NEAR(bag.median_action_interval, 0.02, 1e-9);
  ASSERT_EQ(bag.gap_episodes.size(), 2u);
  EXPECT_EQ(bag.gap_episodes[0].episode, 1);
  EXPECT_EQ(bag.gap_episodes[0].missing_actions, 5);
  EXPECT_NEAR(bag.gap_episodes[0].longest_gap, 0.12, 1e-9);
  EXPECT_NEAR(bag.gap_episodes[0].longest_gap_at, 2.0 + 0.02 * 75, 1e-9);
  EXPECT_EQ(bag.gap_episodes[0].unpaired_actions, 0);
  EXPECT_EQ(bag.gap_episodes[1].episode, 2);
  EXPECT_EQ(bag.gap_episodes[1].missing_actions, 0);
  EXPECT_EQ(bag.gap_episodes[1].unpaired_actions, 3);
  EXPECT_FALSE(bag.gap_episodes[1].dropped);
  bool warned = false;
  for (const std::string& warning : kept.report.warnings)
    warned |= warning.find(
                  "2 episodes have gaps (5 actions missing, 3 without an observation "
                  "within max_slop); kept (episodes.drop_with_gaps: true leaves them "
                  "out); first: episode 1 (t 3.000-3.980, 45 pairs): 5 actions missing "
                  "(longest gap 0.120 s, ending at t 3.500)") != std::string::npos;
  EXPECT_TRUE(warned) << kept.report.to_text();

  DataSpec drop = default_data_spec();
  drop.episodes.drop_with_gaps = true;
  const IngestionResult dropped = ingest_bags(drop, {path("gaps.bag")}, {});
  ASSERT_TRUE(dropped.ok) << dropped.error;
  EXPECT_EQ(dropped.report.bags[0].episode_lengths, (std::vector<std::int64_t>{50}));
  EXPECT_EQ(dropped.report.bags[0].dropped_gap_episodes, 45 + 47);
  EXPECT_EQ(dropped.dataset.size(), 50);
  EXPECT_NE(dropped.report.to_text().find("92 pairs in episodes with gaps (drop_with_gaps)"),
            std::string::npos);
  EXPECT_EQ(parse_data_spec("observation:\n  - {topic: /o, type: adr_imitation/Observation}\n"
                            "action: {topic: /a, type: adr_imitation/Action}\n"
                            "episodes: {action_gap: 1.0, drop_with_gaps: yes}\n")
                .error,
            "data spec: episodes.action_gap: must be > 1 (a multiple of the median action "
            "interval)");
}

// a data-spec joint the bag's JointState never names: the error names the joint
TEST_F(Ingest, AMissingJointIsNamed) {
  {
    rosbag::Bag bag(path("joints.bag"), rosbag::bagmode::Write);
    for (int k = 0; k < 20; ++k) {
      const double t = 10.0 + 0.02 * k;
      sensor_msgs::JointState js;
      js.header.stamp = ros::Time(t);
      js.name = {"shoulder", "wrist"};
      js.position = {0.1, 0.2};
      bag.write("/joint_states", ros::Time(t), js);
      std_msgs::Float64MultiArray command;
      command.data = std::vector<double>{t};
      bag.write("/command", ros::Time(t + 0.001), command);
    }
  }
  const DataSpecResult parsed = parse_data_spec(R"(
observation:
  - {topic: /joint_states, type: sensor_msgs/JointState, joints: [shoulder, elbow], fields: [position]}
action: {topic: /command, type: std_msgs/Float64MultiArray}
max_slop: 0.1
)");
  ASSERT_TRUE(parsed.ok) << parsed.error;
  const IngestionResult result = ingest_bags(parsed.spec, {path("joints.bag")}, {});
  ASSERT_FALSE(result.ok);
  EXPECT_NE(result.error.find("all 20 pairs dropped (wrong_dimension 20); first mismatch: bag '" +
                              path("joints.bag") + "', topic '/joint_states': message 0"),
            std::string::npos)
      << result.error;
  EXPECT_NE(result.error.find(": joint 'elbow' is not in the message (it names: shoulder, wrist)"),
            std::string::npos)
      << result.error;
  EXPECT_NE(result.report.to_text().find("first mismatch: "), std::string::npos);
}

// jittered rates, checked against a brute-force search
TEST_F(Ingest, JitteredRatesMatchBruteForce) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.003, 0.003);
  std::vector<double> fast, slow, acts;
  for (int k = 0; k < 300; ++k)
    fast.push_back(5.0 + 0.01 * k + jitter(rng));  // 100 Hz
  for (int k = 0; k < 90; ++k)
    slow.push_back(5.0 + 0.033 * k + jitter(rng));  // 30 Hz
  for (int k = 0; k < 140; ++k)
    acts.push_back(5.01 + 0.02 * k + jitter(rng));  // 50 Hz
  {
    rosbag::Bag bag(path("jitter.bag"), rosbag::bagmode::Write);
    for (double t : fast)
      bag.write("/fast", ros::Time(t), observation(t, {t}));
    for (double t : slow)
      bag.write("/slow", ros::Time(t), observation(t, {t, 2 * t}));
    for (double t : acts)
      bag.write("/act", ros::Time(t), action(t, {t}));
  }
  DataSpec spec;
  spec.observation.resize(2);
  spec.observation[0].topic = "/fast";
  spec.observation[1].topic = "/slow";
  spec.action.topic = "/act";
  spec.max_slop = 0.03;
  spec.max_dropped_fraction = 0.5;
  const IngestionResult result = ingest_bags(spec, {path("jitter.bag")}, {});
  ASSERT_TRUE(result.ok) << result.error;
  std::vector<std::array<double, 4>> expected;
  for (double a : acts) {
    double f = -1, s = -1;
    for (double t : fast)
      if (t <= a)
        f = std::max(f, t);
    for (double t : slow)
      if (t <= a)
        s = std::max(s, t);
    if (f < 0 || s < 0 || a - f > 0.03 || a - s > 0.03)
      continue;
    expected.push_back({f, s, 2 * s, a});
  }
  ASSERT_EQ(result.dataset.size(), static_cast<std::int64_t>(expected.size()));
  ASSERT_GT(expected.size(), 50u);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      EXPECT_DOUBLE_EQ(result.dataset.observations(k, i), expected[i][k]);
    EXPECT_DOUBLE_EQ(result.dataset.actions(0, i), expected[i][3]);
  }
}

TEST_F(Ingest, MissingFile) {
  const IngestionResult r = ingest_bags(default_data_spec(), {path("nope.bag")}, {});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "bag '" + path("nope.bag") + "': cannot open: No such file or directory");
}

TEST_F(Ingest, NotABag) {
  write_bytes(path("text.bag"), "hello, this is not a bag\n");
  const IngestionResult r = ingest_bags(default_data_spec(), {path("text.bag")}, {});
  EXPECT_EQ(r.error,
            "bag '" + path("text.bag") + "': not a rosbag (no '#ROSBAG V2.0' line at the start)");
}

TEST_F(Ingest, TruncatedBag) {
  write_simple_bag(path("full.bag"), 50);
  const std::string bytes = read_bytes(path("full.bag"));
  for (std::size_t keep : {bytes.size() / 2, bytes.size() - 7, std::size_t{20}}) {
    write_bytes(path("cut.bag"), bytes.substr(0, keep));
    const IngestionResult r = ingest_bags(default_data_spec(), {path("cut.bag")}, {});
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.error.rfind("bag '" + path("cut.bag") + "': truncated", 0), 0u) << r.error;
  }
}

TEST_F(Ingest, ByteCorruptedBag) {
  write_simple_bag(path("full.bag"), 50);
  std::string bytes = read_bytes(path("full.bag"));
  // the bag header record's header length
  bytes[13] = bytes[14] = bytes[15] = bytes[16] = '\xff';
  write_bytes(path("bad.bag"), bytes);
  const IngestionResult r = ingest_bags(default_data_spec(), {path("bad.bag")}, {});
  EXPECT_EQ(r.error, "bag '" + path("bad.bag") +
                         "': truncated or corrupted: record at byte 13 declares a "
                         "4294967295-byte header but the file ends " +
                         std::to_string(bytes.size() - 17) + " bytes later");
}

// random byte corruption: every copy gives an error or ingests; none crashes or allocates
// without bound (each runs in a child process with a 2 GB address-space limit). Returns the
// number of copies refused with an error that names the bag.
int corrupt_and_ingest(const std::string& dir, rosbag::compression::CompressionType compression,
                       int copies, std::uint32_t seed) {
  const std::string full = dir + "/full.bag";
  const int steps = compression == rosbag::compression::Uncompressed ? 60 : 200;
  write_simple_bag(full, copies > 60 ? 3000 : steps, 1.0, 0.1, compression);
  const std::string original = read_bytes(full);
  std::mt19937 rng(seed);
  int errors = 0;
  for (int copy = 0; copy < copies; ++copy) {
    std::string bytes = original;
    std::uniform_int_distribution<std::size_t> where(0, bytes.size() - 1);
    std::uniform_int_distribution<int> byte(0, 255);
    const int count = 1 + copy % (copy % 3 == 0 ? 300 : 20);
    const std::size_t start = where(rng);
    for (int k = 0; k < count; ++k)
      bytes[(start + k * 7) % bytes.size()] = static_cast<char>(byte(rng));
    const std::string file = dir + "/corrupt" + std::to_string(copy) + ".bag";
    write_bytes(file, bytes);
    const pid_t pid = fork();
    EXPECT_GE(pid, 0);
    if (pid == 0) {
      struct rlimit limit = {2ul << 30, 2ul << 30};
      setrlimit(RLIMIT_AS, &limit);
      const IngestionResult r = ingest_bags(default_data_spec(), {file}, {});
      _exit(r.ok ? 0 : (r.error.rfind("bag '" + file + "'", 0) == 0 ? 1 : 2));
    }
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status)) << "copy " << copy << " crashed (signal "
                                   << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << ")";
    EXPECT_NE(WEXITSTATUS(status), 2) << "copy " << copy << ": error does not name the bag";
    errors += WIFEXITED(status) && WEXITSTATUS(status) == 1;
    std::remove(file.c_str());
  }
  return errors;
}

int fuzz_copies(int normal) {
  // ADR_FUZZ_COPIES raises the number of copies for a longer manual run
  return std::getenv("ADR_FUZZ_COPIES") ? std::atoi(std::getenv("ADR_FUZZ_COPIES")) : normal;
}

TEST_F(Ingest, RandomlyCorruptedBagsNeverCrash) {
  EXPECT_GT(corrupt_and_ingest(dir_, rosbag::compression::Uncompressed, fuzz_copies(60), 2024), 20);
}

// compressed chunks are decompressed into a bounded buffer and their records checked before the
// rosbag API reads them
TEST_F(Ingest, RandomlyCorruptedLz4BagsNeverCrash) {
  EXPECT_GT(corrupt_and_ingest(dir_, rosbag::compression::LZ4, fuzz_copies(50), 7), 20);
}

TEST_F(Ingest, RandomlyCorruptedBz2BagsNeverCrash) {
  EXPECT_GT(corrupt_and_ingest(dir_, rosbag::compression::BZ2, fuzz_copies(50), 11), 20);
}

TEST_F(Ingest, AValidEmptyBagIsReportedAsEmpty) {
  { rosbag::Bag bag(path("empty.bag"), rosbag::bagmode::Write); }
  EXPECT_EQ(check_bag_structure(path("empty.bag")),
            "bag '" + path("empty.bag") +
                "': empty: the bag holds no messages (no connections, "
                "no chunks)");
  const IngestionResult r = ingest_bags(default_data_spec(), {path("empty.bag")}, {});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("empty: the bag holds no messages"), std::string::npos) << r.error;
}

TEST_F(Ingest, MissingTopic) {
  {
    rosbag::Bag bag(path("noobs.bag"), rosbag::bagmode::Write);
    bag.write("/adr/action", ros::Time(1.0), action(1.0, {0.1}));
    adr_imitation::EpisodeResult result;
    bag.write("/adr/episode_result", ros::Time(2.0), result);
  }
  const IngestionResult r = ingest_bags(default_data_spec(), {path("noobs.bag")}, {});
  EXPECT_EQ(r.error, "bag '" + path("noobs.bag") +
                         "': topic '/adr/observation' not found (the bag has: /adr/action, "
                         "/adr/episode_result)");
}

TEST_F(Ingest, WrongMessageType) {
  {
    rosbag::Bag bag(path("type.bag"), rosbag::bagmode::Write);
    std_msgs::Float64MultiArray array;
    array.data = std::vector<double>{1.0};
    bag.write("/adr/observation", ros::Time(1.0), array);
    bag.write("/adr/action", ros::Time(1.0), action(1.0, {0.1}));
    bag.write("/adr/episode_result", ros::Time(2.0), adr_imitation::EpisodeResult());
  }
  const IngestionResult r = ingest_bags(default_data_spec(), {path("type.bag")}, {});
  EXPECT_EQ(r.error, "bag '" + path("type.bag") +
                         "', topic '/adr/observation': wrong message type "
                         "std_msgs/Float64MultiArray (the data spec expects "
                         "adr_imitation/Observation)");
}

TEST_F(Ingest, NoDemonstrationData) {
  write_simple_bag(path("sub.bag"), 10);
  IngestionResult r = ingest_bags(default_data_spec(), {}, {path("sub.bag")});
  EXPECT_EQ(r.error, "no demonstration data: no demonstration bags were given");
}

TEST_F(Ingest, DimensionChangingMidBag) {
  {
    rosbag::Bag bag(path("dim.bag"), rosbag::bagmode::Write);
    for (int k = 0; k < 10; ++k) {
      const double t = 1.0 + 0.02 * k;
      bag.write("/adr/observation", ros::Time(t),
                observation(t, k < 6 ? std::vector<double>{1, 2, 3} : std::vector<double>{1, 2}));
      bag.write("/adr/action", ros::Time(t), action(t, {0.1}));
    }
    bag.write("/adr/episode_result", ros::Time(2.0), adr_imitation::EpisodeResult());
  }
  const IngestionResult r = ingest_bags(default_data_spec(), {path("dim.bag")}, {});
  EXPECT_EQ(r.error, "bag '" + path("dim.bag") +
                         "', topic '/adr/observation': message 6 (t=1.120000) has 2 values, "
                         "earlier messages had 3 (dimension changed mid-bag); set 'dim' in the "
                         "data spec to drop such messages instead");
}

TEST_F(Ingest, AllPairsDropped) {
  {
    rosbag::Bag bag(path("late.bag"), rosbag::bagmode::Write);
    for (int k = 0; k < 10; ++k) {
      const double t = 1.0 + 0.02 * k;
      bag.write("/adr/observation", ros::Time(t), observation(t, {1, 2, 3}));
      bag.write("/adr/action", ros::Time(t + 0.5), action(t + 0.5, {0.1}));
    }
    bag.write("/adr/episode_result", ros::Time(2.0), adr_imitation::EpisodeResult());
  }
  const IngestionResult r = ingest_bags(default_data_spec(), {path("late.bag")}, {});
  EXPECT_EQ(r.error, "bag '" + path("late.bag") +
                         "': all 10 pairs dropped (slop_exceeded 10); check the topics' stamps, "
                         "max_slop and time offsets in the data spec");
}

TEST_F(Ingest, PartialFaultsAreCountedAndLimited) {
  const auto write = [&](const std::string& file, int bad) {
    rosbag::Bag bag(file, rosbag::bagmode::Write);
    for (int k = 0; k < 20; ++k) {
      const double t = 1.0 + 0.02 * k;
      bag.write("/adr/observation", ros::Time(t), observation(t, {1.0 * k, 2, 3}));
      const double value = k < bad ? std::nan("") : 0.1 * k;
      bag.write("/adr/action", ros::Time(t), action(t, {value}));
    }
    bag.write("/adr/episode_result", ros::Time(2.0), adr_imitation::EpisodeResult());
  };
  write(path("one.bag"), 1);
  write(path("six.bag"), 6);
  IngestionResult r = ingest_bags(default_data_spec(), {path("one.bag")}, {});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.dataset.size(), 19);
  EXPECT_EQ(r.report.bags[0].dropped[static_cast<int>(PairStatus::kNonFinite)], 1);
  EXPECT_NE(r.report.to_text().find("non_finite 1"), std::string::npos);
  r = ingest_bags(default_data_spec(), {path("six.bag")}, {});
  EXPECT_EQ(r.error, "bag '" + path("six.bag") +
                         "': 6 of 20 pairs dropped (30.0%: non_finite 6), more than "
                         "max_dropped_fraction 0.1");
}

TEST_F(Ingest, NonMonotonicAndWrongDimensionAreCounted) {
  {
    rosbag::Bag bag(path("mixed.bag"), rosbag::bagmode::Write);
    for (int k = 0; k < 20; ++k) {
      const double t = 1.0 + 0.02 * k;
      // observation 5 is stamped in the past (skipped), action 9 too (dropped), action 12 has
      // the wrong length (dropped, the spec fixes dim 1)
      bag.write("/adr/observation", ros::Time(t), observation(k == 5 ? 0.5 : t, {1.0 * k, 2}));
      bag.write(
          "/adr/action", ros::Time(t),
          action(k == 9 ? 0.5 : t, k == 12 ? std::vector<double>{1, 2} : std::vector<double>{0.1}));
    }
    bag.write("/adr/episode_result", ros::Time(2.0), adr_imitation::EpisodeResult());
  }
  DataSpec spec = default_data_spec();
  spec.action.dim = 1;
  spec.max_dropped_fraction = 0.2;
  const IngestionResult r = ingest_bags(spec, {path("mixed.bag")}, {});
  ASSERT_TRUE(r.ok) << r.error;
  const BagReport& bag = r.report.bags[0];
  EXPECT_EQ(bag.dropped[static_cast<int>(PairStatus::kNonMonotonic)], 1);
  EXPECT_EQ(bag.dropped[static_cast<int>(PairStatus::kWrongDimension)], 1);
  EXPECT_EQ(bag.pairs, 18);
  int observation_report = -1;
  for (std::size_t i = 0; i < bag.topics.size(); ++i)
    if (bag.topics[i].topic == "/adr/observation")
      observation_report = static_cast<int>(i);
  ASSERT_GE(observation_report, 0);
  EXPECT_EQ(bag.topics[observation_report].non_monotonic, 1);
  // the action at k = 5 pairs with observation 4 (observation 5 was skipped): 0.02 s old
  EXPECT_DOUBLE_EQ(r.dataset.observations(0, 5), 4.0);
}

TEST_F(Ingest, RewardTopicAndTimeGapEpisodes) {
  {
    rosbag::Bag bag(path("reward.bag"), rosbag::bagmode::Write);
    for (int k = 0; k < 20; ++k) {
      const double t = 1.0 + 0.02 * k + (k >= 10 ? 5.0 : 0.0);  // a 5 s gap after 10 steps
      bag.write("/adr/observation", ros::Time(t), observation(t, {1.0 * k, 2}));
      bag.write("/adr/action", ros::Time(t), action(t, {0.1 * k}));
      std_msgs::Float64 reward;
      reward.data = k < 10 ? 1.0 : 2.0;
      bag.write("/reward", ros::Time(t + 0.01), reward);
    }
  }
  DataSpec spec = default_data_spec();
  spec.episodes.split = EpisodeSplit::kTimeGap;
  spec.episodes.gap = 1.0;
  spec.reward.source = RewardSource::kTopic;
  spec.reward.topic = "/reward";
  const IngestionResult r = ingest_bags(spec, {path("reward.bag")}, {});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.report.bags[0].episode_lengths, (std::vector<std::int64_t>{10, 10}));
  const auto returns = core::episode_returns(r.dataset);
  ASSERT_EQ(returns.size(), 2u);
  EXPECT_DOUBLE_EQ(returns[0].second, 10.0);
  EXPECT_DOUBLE_EQ(returns[1].second, 20.0);
}

TEST(Composer, LiveUpdateAndCompose) {
  const DataSpecResult parsed = parse_data_spec(R"(
observation:
  - {topic: /joint_states, type: sensor_msgs/JointState, joints: [b, a], fields: [position]}
  - {topic: /obs, type: adr_imitation/Observation, dim: 2}
action: {topic: /act, type: adr_imitation/Action}
max_slop: 0.05
)");
  ASSERT_TRUE(parsed.ok) << parsed.error;
  ObservationComposer composer(parsed.spec);
  ASSERT_TRUE(composer.dimensions_known());
  EXPECT_EQ(composer.dimension(), 4);
  Eigen::VectorXd out = Eigen::VectorXd::Constant(4, -7);
  EXPECT_EQ(composer.compose(1.0, out.data()), PairStatus::kBeforeFirstObservation);
  sensor_msgs::JointState js;
  js.header.stamp = ros::Time(1.0);
  js.name = {"a", "b"};
  js.position = {1.0, 2.0};
  EXPECT_TRUE(composer.update(0, js, ros::Time(1.0)));
  EXPECT_EQ(composer.compose(1.0, out.data()), PairStatus::kBeforeFirstObservation);
  EXPECT_EQ(composer.last_failed_source(), 1);
  EXPECT_TRUE(composer.update(1, observation(0.99, {5, 6}), ros::Time(1.0)));
  ASSERT_EQ(composer.compose(1.01, out.data()), PairStatus::kOk);
  EXPECT_EQ(out, (Eigen::Vector4d(2, 1, 5, 6)));
  EXPECT_EQ(composer.compose(1.2, out.data()), PairStatus::kSlopExceeded);
  js.header.stamp = ros::Time(1.1);
  EXPECT_TRUE(composer.update(0, js, ros::Time(1.1)));
  EXPECT_TRUE(composer.update(1, observation(1.1, {5, 6, 7}), ros::Time(1.1)));
  EXPECT_EQ(composer.compose(1.1, out.data()), PairStatus::kWrongDimension);
  EXPECT_FALSE(composer.update(1, observation(1.0, {5, 6}), ros::Time(1.1)));  // older
  js.position[0] = std::nan("");
  EXPECT_TRUE(composer.update(0, js, ros::Time(1.1)));
  EXPECT_TRUE(composer.update(1, observation(1.1, {5, 6}), ros::Time(1.1)));
  EXPECT_EQ(composer.compose(1.1, out.data()), PairStatus::kNonFinite);
}

TEST(BagCheck, SoundBagPassesAndMessageBytesAreBounded) {
  char pattern[] = "/tmp/adr_bagcheck_XXXXXX";
  const std::string dir = mkdtemp(pattern);
  write_simple_bag(dir + "/ok.bag", 2000);  // more than one chunk
  EXPECT_EQ(check_bag_structure(dir + "/ok.bag"), "");
  std::filesystem::remove_all(dir);
  // an Observation whose array length claims 2^31 doubles
  std::vector<std::uint8_t> bytes(4 + 8 + 4 + 4, 0);
  bytes[16] = 0x00;
  bytes[17] = 0x00;
  bytes[18] = 0x00;
  bytes[19] = 0x80;
  EXPECT_FALSE(check_message_bytes(WireType::kObservation, bytes.data(), bytes.size()));
  bytes[19] = 0x00;
  EXPECT_TRUE(check_message_bytes(WireType::kObservation, bytes.data(), bytes.size()));
}

}  // namespace
}  // namespace adr_imitation::ingest
