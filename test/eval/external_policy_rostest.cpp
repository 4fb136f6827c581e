// A policy node that is not the package's (examples/python_policy_node.py) drives the
// simulator through evaluate.launch with policy_server:=false: episodes complete at the task's
// full length with every action accepted, so the node kept the lockstep contract.
#include <adr_imitation/EpisodeResult.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <mutex>
#include <vector>

namespace {

std::mutex g_mutex;
std::vector<adr_imitation::EpisodeResult> g_results;

void on_result(const adr_imitation::EpisodeResult::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_results.push_back(*msg);
}

TEST(ExternalPolicy, ThePythonExampleNodeDrivesTheSimulatorInLockstep) {
  ros::NodeHandle node;
  ros::Subscriber subscriber = node.subscribe("adr/episode_result", 10, &on_result);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(150.0);
  while (ros::WallTime::now() < end) {
    {
      std::lock_guard<std::mutex> lock(g_mutex);
      if (g_results.size() >= 2)
        break;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> lock(g_mutex);
  ASSERT_GE(g_results.size(), 2u) << "the external policy did not complete two episodes";
  for (const auto& result : g_results) {
    EXPECT_EQ(result.task, "pendulum");
    EXPECT_GT(result.length, 0u);
    EXPECT_EQ(result.termination_reason, "truncated");  // ran the task's full length
    EXPECT_EQ(result.rejected_actions, 0u);
    EXPECT_EQ(result.behaviour, "policy");
  }
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "external_policy_rostest");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
