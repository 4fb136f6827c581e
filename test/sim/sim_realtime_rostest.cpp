// rostest of the simulator node in real-time mode: fixed rate with zero-order hold, the measured
// real-time factor is published and close to the requested one, a wrong-length command is
// rejected and counted, and nothing stops.
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>

#include <atomic>
#include <mutex>
#include <vector>

namespace {

std::mutex mutex;
std::vector<double> factors;
std::vector<adr_imitation::EpisodeResult> results;
std::atomic<long> observations{0};

void on_factor(const std_msgs::Float64::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex);
  factors.push_back(msg->data);
}
void on_result(const adr_imitation::EpisodeResult::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex);
  results.push_back(*msg);
}
void on_observation(const adr_imitation::Observation::ConstPtr&) {
  ++observations;
}

TEST(SimNodeRealtime, RunsAtTheRequestedFactorAndRejectsBadCommands) {
  ros::NodeHandle node;
  auto command_pub = node.advertise<std_msgs::Float64MultiArray>("adr/command", 10);
  // wrong length (2 instead of 1): rejected, counted, previous action held
  const ros::WallTime start = ros::WallTime::now();
  const long observations_at_start = observations;
  std_msgs::Float64MultiArray bad;
  bad.data = {0.1, 0.2};
  while ((ros::WallTime::now() - start).toSec() < 3.0) {
    command_pub.publish(bad);
    ros::WallDuration(0.2).sleep();
  }
  const double elapsed = (ros::WallTime::now() - start).toSec();
  // pendulum: 0.02 s control period at real-time factor 2 -> 100 observations per second
  const double rate = (observations - observations_at_start) / elapsed;
  EXPECT_GT(rate, 70.0);
  EXPECT_LT(rate, 130.0);
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_GE(factors.size(), 2u);
  EXPECT_NEAR(factors.back(), 2.0, 0.3);
  // 50-step episodes (1 s simulated) end about every 0.5 s wall
  ASSERT_GE(results.size(), 2u);
  long rejected = 0;
  for (const auto& result : results) {
    EXPECT_EQ(result.length, 50u);
    rejected += result.rejected_actions;
  }
  EXPECT_GT(rejected, 0);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_realtime_rostest");
  ros::NodeHandle node;
  auto s1 = node.subscribe("adr/sim/real_time_factor", 100, on_factor);
  auto s2 = node.subscribe("adr/episode_result", 100, on_result);
  auto s3 = node.subscribe("adr/observation", 1000, on_observation);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(20);
  while (ros::WallTime::now() < end && (s1.getNumPublishers() == 0 || s3.getNumPublishers() == 0)) {
    ros::WallDuration(0.05).sleep();
  }
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
