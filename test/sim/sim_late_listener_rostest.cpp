// rostest of ~wait_for_result_subscribers: the simulator and a policy (the responder) run
// first; this listener subscribes to the episode results only seconds later, when two 40-step
// episodes answered at once would long be over. With the parameter at 1 the simulator holds
// the first episode until this subscription exists, so both episodes arrive, with the seeds of
// the seed sequence and their full length.
#include <adr_imitation/EpisodeResult.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <mutex>
#include <vector>

namespace {

std::mutex mutex;
std::vector<adr_imitation::EpisodeResult> results;

void on_result(const adr_imitation::EpisodeResult::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex);
  results.push_back(*msg);
}

std::size_t result_count() {
  std::lock_guard<std::mutex> lock(mutex);
  return results.size();
}

TEST(SimNodeLateListener, GetsEveryEpisode) {
  ros::NodeHandle node;
  // the simulator and the responder are up well before this (both start with the launch)
  ros::WallDuration(3.0).sleep();
  ros::Subscriber subscriber = node.subscribe("adr/episode_result", 10, on_result);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(30.0);
  while (result_count() < 2 && ros::WallTime::now() < end)
    ros::WallDuration(0.01).sleep();
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(results.size(), 2u) << "episode results published before this listener subscribed "
                                   "are lost";
  EXPECT_EQ(results[0].seed, 300u);
  EXPECT_EQ(results[1].seed, 301u);
  for (const auto& result : results) {
    EXPECT_EQ(result.length, 40u);
    EXPECT_EQ(result.termination_reason, "truncated");
  }
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_late_listener_rostest");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
