// Episode splitting per role: `episodes.demonstrations` / `episodes.suboptimal` parsed (each
// key they leave out taken from `episodes`), their errors with the exact messages, the normal
// form (unchanged for a spec without them, read back for one with them), and ingestion of a
// demonstration bag without any marker kept as one episode while the suboptimal bag splits at
// its markers; a single `episodes:` block behaves as before.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "adr_imitation/ingest/bag_ingest.h"
#include "adr_imitation/ingest/data_spec.h"
#include "test_bags.h"

namespace adr_imitation::ingest {
namespace {

using test_bags::action;
using test_bags::observation;

const std::string kTopics =
    "observation:\n  - {topic: /adr/observation, type: adr_imitation/Observation}\n"
    "action: {topic: /adr/action, type: adr_imitation/Action}\n";

std::string error_of(const std::string& text) {
  return parse_data_spec(kTopics + text).error;
}

// `steps` pairs at 50 Hz from t = 1 (a pause of `pause` seconds before step `pause_at`), and an
// episode result after every step k with k % marker_every == marker_every - 1 (no markers for
// marker_every 0)
void write_bag(const std::string& path, int steps, int marker_every, int pause_at = -1,
               double pause = 0.0) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  double t = 1.0;
  for (int k = 0; k < steps; ++k, t += 0.02) {
    if (k == pause_at)
      t += pause;
    bag.write("/adr/observation", ros::Time(t), observation(t, {0.1 * k, 1.0, -0.5 * k}));
    bag.write("/adr/action", ros::Time(t), action(t, {0.01 * k}));
    if (marker_every > 0 && k % marker_every == marker_every - 1) {
      adr_imitation::EpisodeResult result;
      result.header.stamp = ros::Time(t + 0.01);
      result.episode_return = 2.0;
      result.length = marker_every;
      bag.write("/adr/episode_result", ros::Time(t + 0.01), result);
    }
  }
}

TEST(EpisodeRoles, ARoleTakesTheKeysItLeavesOutFromEpisodes) {
  const DataSpecResult parsed = parse_data_spec(kTopics +
                                                "episodes:\n"
                                                "  split: topic\n"
                                                "  topic: /adr/episode_result\n"
                                                "  min_length: 3\n"
                                                "  demonstrations:\n"
                                                "    split: time_gap\n"
                                                "    gap: 2.5\n"
                                                "reward: {source: episode_return}\n");
  ASSERT_TRUE(parsed.ok) << parsed.error;
  const DataSpec& spec = parsed.spec;
  ASSERT_TRUE(spec.demonstration_episodes.has_value());
  EXPECT_FALSE(spec.suboptimal_episodes.has_value());
  const EpisodeSpec& demonstrations = spec.episodes_of(core::Source::kDemonstration);
  EXPECT_EQ(demonstrations.split, EpisodeSplit::kTimeGap);
  EXPECT_EQ(demonstrations.gap, 2.5);
  EXPECT_EQ(demonstrations.min_length, 3);  // from episodes
  EXPECT_EQ(demonstrations.topic, "/adr/episode_result");
  const EpisodeSpec& suboptimal = spec.episodes_of(core::Source::kSuboptimal);
  EXPECT_EQ(&suboptimal, &spec.episodes);
  EXPECT_EQ(suboptimal.split, EpisodeSplit::kTopic);
  EXPECT_FALSE(spec.has_episode_returns(core::Source::kDemonstration));
  EXPECT_TRUE(spec.has_episode_returns(core::Source::kSuboptimal));
  EXPECT_EQ(spec.episodes_key(core::Source::kDemonstration), "episodes.demonstrations");
  EXPECT_EQ(spec.episodes_key(core::Source::kSuboptimal), "episodes");

  // the normal form spells the role's block out in full and reads back the same
  const std::string yaml = to_yaml(spec);
  EXPECT_NE(yaml.find("  demonstrations:\n    split: time_gap\n    topic: "
                      "\"/adr/episode_result\"\n    stamp: header\n    gap: 2.5\n"
                      "    min_length: 3\n"),
            std::string::npos)
      << yaml;
  EXPECT_EQ(yaml.find("  suboptimal:"), std::string::npos) << yaml;
  const DataSpecResult again = parse_data_spec(yaml);
  ASSERT_TRUE(again.ok) << again.error << "\n" << yaml;
  EXPECT_EQ(to_yaml(again.spec), yaml);
  ASSERT_TRUE(again.spec.demonstration_episodes.has_value());
  EXPECT_EQ(again.spec.demonstration_episodes->gap, 2.5);
}

// what a model file of an earlier version stores reads back as it was written
TEST(EpisodeRoles, ASpecWithoutRolesKeepsItsNormalForm) {
  const std::string stored =
      "# data spec (normal form, written by adr_imitation)\n"
      "observation:\n"
      "  - topic: \"/adr/observation\"\n"
      "    type: adr_imitation/Observation\n"
      "    indices: []\n"
      "    dim: 3\n"
      "    stamp: header\n"
      "    time_offset: 0\n"
      "action:\n"
      "  topic: \"/adr/action\"\n"
      "  type: adr_imitation/Action\n"
      "  indices: []\n"
      "  dim: 1\n"
      "  stamp: observation_stamp\n"
      "  time_offset: 0\n"
      "max_slop: 0.050000000000000003\n"
      "max_dropped_fraction: 0.10000000000000001\n"
      "repeated_observation: first_answer\n"
      "episodes:\n"
      "  split: topic\n"
      "  topic: \"/adr/episode_result\"\n"
      "  stamp: header\n"
      "  gap: 1\n"
      "  min_length: 1\n"
      "  action_gap: 1.5\n"
      "  drop_with_gaps: false\n"
      "reward:\n"
      "  source: episode_return\n"
      "  topic: \"\"\n"
      "  time_offset: 0\n";
  const DataSpecResult parsed = parse_data_spec(stored);
  ASSERT_TRUE(parsed.ok) << parsed.error;
  EXPECT_FALSE(parsed.spec.demonstration_episodes.has_value());
  EXPECT_FALSE(parsed.spec.suboptimal_episodes.has_value());
  EXPECT_EQ(to_yaml(parsed.spec), stored);
}

TEST(EpisodeRoles, ErrorsNameTheRolesKey) {
  EXPECT_EQ(error_of("episodes:\n  demonstrations: {splitt: per_bag}\n"),
            "data spec: episodes.demonstrations.splitt: unknown key (allowed: action_gap, "
            "drop_with_gaps, gap, min_length, split, stamp, topic)");
  EXPECT_EQ(error_of("episodes:\n  split: topic\n  topic: /e\n  suboptimal: {split: markers}\n"),
            "data spec: episodes.suboptimal.split: must be per_bag, topic or time_gap, got "
            "'markers'");
  EXPECT_EQ(error_of("episodes:\n  demonstration: {split: per_bag}\n"),
            "data spec: episodes.demonstration: unknown key (allowed: action_gap, demonstrations, "
            "drop_with_gaps, gap, min_length, split, stamp, suboptimal, topic)");
  EXPECT_EQ(error_of("episodes:\n  suboptimal: {split: topic}\n"),
            "data spec: episodes.suboptimal.topic: split 'topic' needs the marker topic");
  EXPECT_EQ(error_of("episodes:\n  demonstrations: {split: time_gap, gap: 0}\n"),
            "data spec: episodes.demonstrations.gap: must be > 0 seconds");
  EXPECT_EQ(error_of("episodes:\n  demonstrations: {min_length: 0}\n"),
            "data spec: episodes.demonstrations.min_length: must be >= 1");
  EXPECT_EQ(error_of("episodes:\n  demonstrations: per_bag\n"),
            "data spec: episodes.demonstrations: must be a mapping");
  EXPECT_EQ(error_of("episodes:\n  split: per_bag\n  demonstrations: {stamp: late}\n"),
            "data spec: episodes.demonstrations.stamp: must be 'header' or 'receive', got 'late'");
  // episode returns need a role that splits at the markers
  EXPECT_EQ(error_of("episodes:\n  split: topic\n  topic: /e\n  demonstrations: {split: "
                     "per_bag}\n  suboptimal: {split: time_gap}\nreward: {source: "
                     "episode_return}\n"),
            "data spec: reward.source: 'episode_return' needs episodes.split 'topic' with an "
            "adr_imitation/EpisodeResult topic");
  EXPECT_TRUE(parse_data_spec(kTopics +
                              "episodes:\n  split: per_bag\n  suboptimal: {split: topic, topic: "
                              "/e}\nreward: {source: episode_return}\n")
                  .ok);
}

class EpisodeRolesIngest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/adr_episode_roles_test_XXXXXX";
    dir_ = mkdtemp(pattern);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

TEST_F(EpisodeRolesIngest, ADemonstrationWithoutMarkersIsOneEpisodeBesideLogsSplitAtMarkers) {
  write_bag(path("demo.bag"), 100, 0);  // an operator's demonstration: no marker at all
  write_bag(path("logs.bag"), 150, 50);
  DataSpec spec = default_data_spec();  // split at /adr/episode_result, returns from it
  EpisodeSpec per_bag = spec.episodes;
  per_bag.split = EpisodeSplit::kPerBag;
  spec.demonstration_episodes = per_bag;
  const IngestionResult r = ingest_bags(spec, {path("demo.bag")}, {path("logs.bag")});
  ASSERT_TRUE(r.ok) << r.error;
  const BagReport& demo = r.report.bags[0];
  EXPECT_EQ(demo.episode_lengths, (std::vector<std::int64_t>{100}));
  EXPECT_EQ(demo.total_dropped(), 0);
  ASSERT_EQ(demo.kept_episodes.size(), 1u);
  EXPECT_EQ(demo.kept_episodes[0].episode, 0);
  EXPECT_DOUBLE_EQ(demo.kept_episodes[0].start, 1.0);
  const BagReport& logs = r.report.bags[1];
  EXPECT_EQ(logs.episode_lengths, (std::vector<std::int64_t>{50, 50, 50}));
  EXPECT_EQ(logs.dropped_no_episode_return, 0);
  ASSERT_EQ(logs.kept_episodes.size(), 3u);
  EXPECT_EQ(logs.kept_episodes[2].episode, 2);
  EXPECT_EQ(r.dataset.size(), 250);
  EXPECT_EQ(r.report.summary.episodes, 4);
  // the demonstration has no return, so the dataset carries none; the report says why
  EXPECT_FALSE(r.dataset.has_rewards());
  ASSERT_EQ(r.report.notes.size(), 1u);
  EXPECT_EQ(r.report.notes[0],
            "no rewards in the dataset: the demonstration bags' episodes have no return "
            "(reward.source episode_return takes them from the markers, and "
            "episodes.demonstrations.split is per_bag); bc_top cannot rank them");
  EXPECT_NE(r.report.to_text().find("note: no rewards in the dataset"), std::string::npos);
}

TEST_F(EpisodeRolesIngest, DemonstrationsSplitAtPausesWhileLogsSplitAtMarkers) {
  write_bag(path("demo.bag"), 100, 0, 40, 3.0);  // two demonstrations, 3 s apart
  write_bag(path("logs.bag"), 100, 50);
  DataSpec spec = default_data_spec();
  spec.reward.source = RewardSource::kNone;
  EpisodeSpec by_gap = spec.episodes;
  by_gap.split = EpisodeSplit::kTimeGap;
  by_gap.gap = 1.0;
  spec.demonstration_episodes = by_gap;
  const IngestionResult r = ingest_bags(spec, {path("demo.bag")}, {path("logs.bag")});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.report.bags[0].episode_lengths, (std::vector<std::int64_t>{40, 60}));
  EXPECT_EQ(r.report.bags[1].episode_lengths, (std::vector<std::int64_t>{50, 50}));
  EXPECT_TRUE(r.report.notes.empty());
}

// one `episodes:` for every bag, as before: the demonstration's pairs after its last marker have
// no return and are dropped, and a bag without the marker topic is refused
TEST_F(EpisodeRolesIngest, OneEpisodesBlockSplitsEveryBagAsBefore) {
  write_bag(path("demo.bag"), 90, 50);  // its last 40 pairs after the last marker
  write_bag(path("logs.bag"), 100, 50);
  write_bag(path("plain.bag"), 100, 0);
  DataSpec spec = default_data_spec();
  spec.max_dropped_fraction = 1.0;
  const IngestionResult r = ingest_bags(spec, {path("demo.bag")}, {path("logs.bag")});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.report.bags[0].episode_lengths, (std::vector<std::int64_t>{50}));
  EXPECT_EQ(r.report.bags[0].dropped_no_episode_return, 40);
  EXPECT_EQ(r.report.bags[1].episode_lengths, (std::vector<std::int64_t>{50, 50}));
  EXPECT_TRUE(r.dataset.has_rewards());
  EXPECT_TRUE(r.report.notes.empty());
  const IngestionResult plain = ingest_bags(spec, {path("plain.bag")}, {path("logs.bag")});
  EXPECT_FALSE(plain.ok);
  EXPECT_EQ(plain.error, "bag '" + path("plain.bag") +
                             "': topic '/adr/episode_result' not found (the bag has: /adr/action, "
                             "/adr/observation)");
}

}  // namespace
}  // namespace adr_imitation::ingest
