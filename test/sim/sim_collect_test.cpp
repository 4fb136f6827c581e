// The collect CLI: a bag it writes reads back (rosbag C++ API and `rosbag info`) with the
// expected message counts, consistent monotonic stamps, and episode results equal to an
// in-process evaluation with the same seeds.
#include <adr_imitation/Action.h>
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <std_msgs/Float64MultiArray.h>
#include <tf2_msgs/TFMessage.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include "../common/process.h"
#include "adr_imitation/sim/behaviour.h"
#include "adr_imitation/sim/builtin_tasks.h"
#include "adr_imitation/sim/rollout.h"

namespace {

using namespace adr_imitation;

using adr_imitation::test_support::run;

class Collect : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/adr_collect_test_XXXXXX";
    dir_ = mkdtemp(pattern);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(Collect, BagHasExpectedCountsStampsAndResults) {
  const std::string bag_path = dir_ + "/reacher.bag";
  std::string output;
  const std::string command = std::string(COLLECT_BIN) +
                              " --task reacher --behaviour noisy_expert --episodes 3 --seed 11 "
                              "--max-episode-steps 50 --output " +
                              bag_path;
  ASSERT_EQ(run(command, output), 0) << output;
  EXPECT_NE(output.find("task reacher, behaviour noisy_expert, 3 episodes"), std::string::npos)
      << output;
  EXPECT_NE(output.find("mean return"), std::string::npos) << output;

  // the same episodes in-process
  auto loaded = sim::Environment::load(sim::builtin_task_path("reacher"));
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  loaded.env->set_max_episode_steps(50);
  std::string error;
  auto behaviour = sim::make_behaviour("noisy_expert", *loaded.env, error);
  ASSERT_TRUE(behaviour) << error;
  const auto expected = sim::evaluate(*loaded.env, *behaviour, 3, 11);
  const double period = loaded.env->control_period();
  const int bodies = loaded.env->num_bodies() - 1;

  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  std::map<std::string, int> counts;
  std::map<std::string, ros::Time> last;
  std::vector<adr_imitation::EpisodeResult> results;
  std::vector<ros::Time> observation_stamps, action_observation_stamps;
  for (const rosbag::MessageInstance& m : view) {
    ++counts[m.getTopic()];
    // per topic, record time strictly increases
    if (last.count(m.getTopic())) {
      EXPECT_GT(m.getTime(), last[m.getTopic()]) << m.getTopic();
    }
    last[m.getTopic()] = m.getTime();
    if (auto obs = m.instantiate<adr_imitation::Observation>()) {
      EXPECT_EQ(obs->header.stamp, m.getTime());
      EXPECT_EQ(obs->data.size(), static_cast<std::size_t>(loaded.env->observation_dim()));
      observation_stamps.push_back(obs->header.stamp);
    } else if (auto action = m.instantiate<adr_imitation::Action>()) {
      EXPECT_EQ(action->header.stamp, m.getTime());
      action_observation_stamps.push_back(action->observation_stamp);
      EXPECT_EQ(action->data.size(), 2u);
    } else if (auto result = m.instantiate<adr_imitation::EpisodeResult>()) {
      results.push_back(*result);
    } else if (auto tf = m.instantiate<tf2_msgs::TFMessage>()) {
      ASSERT_EQ(tf->transforms.size(), static_cast<std::size_t>(bodies));
      EXPECT_EQ(tf->transforms[0].header.frame_id, "world");
      EXPECT_EQ(tf->transforms[0].child_frame_id, "upper_arm");
    }
  }
  EXPECT_EQ(counts["/adr/observation"], 150);
  EXPECT_EQ(counts["/adr/action"], 150);
  EXPECT_EQ(counts["/adr/command"], 150);
  EXPECT_EQ(counts["/joint_states"], 150);
  EXPECT_EQ(counts["/tf"], 150);
  EXPECT_EQ(counts["/adr/episode_result"], 3);
  ASSERT_EQ(results.size(), 3u);
  for (int e = 0; e < 3; ++e) {
    EXPECT_EQ(results[e].episode, static_cast<unsigned>(e));
    EXPECT_EQ(results[e].seed, 11u + e);
    EXPECT_EQ(results[e].length, 50u);
    EXPECT_EQ(results[e].termination_reason, "truncated");
    EXPECT_EQ(results[e].task, "reacher");
    EXPECT_EQ(results[e].behaviour, "noisy_expert");
    EXPECT_DOUBLE_EQ(results[e].episode_return, expected.episodes[e].episode_return);
    EXPECT_DOUBLE_EQ(results[e].normalized_score, expected.episodes[e].normalized_score);
  }
  // stamps: 1.0 s origin, control period apart, one period gap between episodes
  ASSERT_EQ(observation_stamps.size(), 150u);
  EXPECT_EQ(action_observation_stamps, observation_stamps);  // every action answers one
  EXPECT_DOUBLE_EQ(observation_stamps[0].toSec(), 1.0);
  EXPECT_NEAR((observation_stamps[1] - observation_stamps[0]).toSec(), period, 1e-9);
  EXPECT_NEAR((observation_stamps[50] - observation_stamps[49]).toSec(), 2 * period, 1e-9);
  bag.close();

  // the Python tools read it too
  ASSERT_EQ(run("/usr/bin/python3 /usr/bin/rosbag info " + bag_path, output), 0) << output;
  EXPECT_NE(output.find("/adr/observation      150 msgs    : adr_imitation/Observation"),
            std::string::npos)
      << output;
  EXPECT_NE(output.find("/adr/episode_result     3 msgs"), std::string::npos) << output;
}

TEST_F(Collect, BadArgumentsAreNamed) {
  std::string output;
  EXPECT_EQ(run(std::string(COLLECT_BIN) + " --task nosuch --output " + dir_ + "/x.bag", output),
            1);
  EXPECT_NE(output.find("collect: " + sim::builtin_tasks_dir() +
                        "/nosuch/task.yaml: cannot open task file"),
            std::string::npos)
      << output;
  EXPECT_EQ(run(std::string(COLLECT_BIN) + " --task pendulum --behaviour wise --output " + dir_ +
                    "/x.bag",
                output),
            1);
  EXPECT_NE(output.find("collect: unknown behaviour 'wise'"), std::string::npos) << output;
  EXPECT_EQ(run(std::string(COLLECT_BIN) + " --task pendulum --episodes 0 --output x.bag", output),
            2);
  EXPECT_NE(output.find("collect: --episodes must be an integer >= 1, got '0'"), std::string::npos)
      << output;
  EXPECT_EQ(
      run(std::string(COLLECT_BIN) + " --task pendulum --output /nonexistent/dir/x.bag", output),
      1);
  EXPECT_NE(output.find("collect: cannot write bag '/nonexistent/dir/x.bag'"), std::string::npos)
      << output;
}

}  // namespace
