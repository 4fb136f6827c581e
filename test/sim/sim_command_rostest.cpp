// rostest of the simulator node in lockstep with Float64MultiArray commands (ros_control
// convention) and auto_reset off: an episode completes, the node then waits for ~reset, and a
// reset without a seed continues the node's seed sequence.
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <adr_imitation/Reset.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <vector>

#include "../common/wait_for.h"

namespace {

std::mutex mutex;
std::vector<adr_imitation::EpisodeResult> results;
std::atomic<long> observations{0};

void on_result(const adr_imitation::EpisodeResult::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex);
  results.push_back(*msg);
}
void on_observation(const adr_imitation::Observation::ConstPtr&) {
  ++observations;
}

std::size_t result_count() {
  std::lock_guard<std::mutex> lock(mutex);
  return results.size();
}

using adr_imitation::test_support::wait_for;

TEST(SimNodeCommand, EpisodeEndsThenWaitsForReset) {
  ASSERT_TRUE(wait_for([] { return result_count() >= 1; }, 20.0));
  const long after_end = observations;
  ros::WallDuration(0.5).sleep();
  EXPECT_EQ(observations, after_end) << "the node went on without ~reset";
  EXPECT_EQ(result_count(), 1u);
  {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(results[0].length, 20u);
    EXPECT_EQ(results[0].seed, 5u);
    EXPECT_EQ(results[0].termination_reason, "truncated");
    EXPECT_EQ(results[0].rejected_actions, 0u);
  }
  adr_imitation::Reset reset;  // no seed: the next of the node's sequence
  ASSERT_TRUE(ros::service::call("/adr_sim/reset", reset));
  EXPECT_TRUE(reset.response.success);
  EXPECT_EQ(reset.response.message, "episode 1 started with seed 6");
  ASSERT_TRUE(wait_for([] { return result_count() >= 2; }, 20.0));
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(results[1].seed, 6u);
  EXPECT_EQ(results[1].length, 20u);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_command_rostest");
  ros::NodeHandle node;
  auto s1 = node.subscribe("adr/episode_result", 100, on_result);
  auto s2 = node.subscribe("adr/observation", 1000, on_observation);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  wait_for([&] { return s1.getNumPublishers() > 0 && s2.getNumPublishers() > 0; }, 20.0);
  // the node starts paused: unpause once our subscribers are connected
  std_srvs::Trigger unpause;
  if (!ros::service::waitForService("/adr_sim/unpause", ros::Duration(20)) ||
      !ros::service::call("/adr_sim/unpause", unpause)) {
    ADD_FAILURE() << "the sim node did not come up";
  }
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
