// rostest of the simulator node in lockstep against the C++ responder (another process, which
// answers every 7th observation with NaN): episodes complete and count the rejected actions,
// tf / joint states / markers are published, /clock stays monotonic across a reset, and the
// reset / pause / step / unpause services behave.
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <adr_imitation/Reset.h>
#include <adr_imitation/Step.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <vector>

#include "../common/wait_for.h"
#include "adr_imitation/sim/builtin_tasks.h"
#include "adr_imitation/sim/environment.h"

namespace {

using adr_imitation::test_support::wait_for;

struct Recorder {
  std::mutex mutex;
  std::vector<adr_imitation::EpisodeResult> results;
  std::vector<ros::Time> clock;
  std::atomic<long> observations{0};
  sensor_msgs::JointState joints;
  std::size_t markers = 0;
};
Recorder recorder;

TEST(SimNode, LockstepEpisodesCompleteAndCountNanActions) {
  ASSERT_TRUE(wait_for(
      [] {
        std::lock_guard<std::mutex> lock(recorder.mutex);
        return recorder.results.size() >= 2;
      },
      30.0));
  std::lock_guard<std::mutex> lock(recorder.mutex);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& result = recorder.results[i];
    EXPECT_EQ(result.task, "pendulum");
    EXPECT_EQ(result.episode, i);
    EXPECT_EQ(result.seed, 100u + i);  // ~seed 100 in the launch file
    EXPECT_EQ(result.length, 40u);     // ~max_episode_steps
    EXPECT_EQ(result.termination_reason, "truncated");
    EXPECT_EQ(result.behaviour, "policy");
    // every 7th of the 40 answers is NaN
    EXPECT_GE(result.rejected_actions, 5u);
    EXPECT_LE(result.rejected_actions, 6u);
    EXPECT_TRUE(std::isfinite(result.episode_return));
  }
}

TEST(SimNode, TfJointStatesAndMarkersArePublished) {
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  std::string error;
  EXPECT_TRUE(
      wait_for([&] { return buffer.canTransform("world", "pole", ros::Time(0), &error); }, 10.0))
      << error;
  EXPECT_TRUE(wait_for(
      [] {
        std::lock_guard<std::mutex> lock(recorder.mutex);
        return recorder.joints.name.size() == 1 && recorder.markers == 3;
      },
      10.0));
  std::lock_guard<std::mutex> lock(recorder.mutex);
  ASSERT_EQ(recorder.joints.name.size(), 1u);
  EXPECT_EQ(recorder.joints.name[0], "hinge");
  EXPECT_EQ(recorder.markers, 3u);  // base, rod, bob
}

TEST(SimNode, ResetReturnsTheSeededObservationAndClockStaysMonotonic) {
  ASSERT_TRUE(ros::service::waitForService("/adr_sim/reset", ros::Duration(10)));
  ros::WallDuration(0.3).sleep();
  std::size_t clock_before_reset;
  {
    std::lock_guard<std::mutex> lock(recorder.mutex);
    clock_before_reset = recorder.clock.size();
  }
  // make sure the reset interrupts a started episode: a reset landing exactly between two
  // episodes (step 0) has no episode to report. Paused, a fresh reset and 5 held-action steps
  // put the episode at step 5 (episodes are 40 steps), then the reset under test follows.
  std_srvs::Trigger trigger;
  ASSERT_TRUE(ros::service::call("/adr_sim/pause", trigger));
  adr_imitation::Reset fresh;
  fresh.request.use_seed = true;
  fresh.request.seed = 99;
  ASSERT_TRUE(ros::service::call("/adr_sim/reset", fresh));
  adr_imitation::Step step;
  step.request.steps = 5;
  ASSERT_TRUE(ros::service::call("/adr_sim/step", step));
  ASSERT_EQ(step.response.steps_done, 5u) << step.response.message;
  adr_imitation::Reset reset;
  reset.request.use_seed = true;
  reset.request.seed = 1234;
  ASSERT_TRUE(ros::service::call("/adr_sim/reset", reset));
  ASSERT_TRUE(ros::service::call("/adr_sim/unpause", trigger));
  EXPECT_TRUE(reset.response.success) << reset.response.message;
  // the same observation as an in-process environment reset with that seed
  auto env =
      adr_imitation::sim::Environment::load(adr_imitation::sim::builtin_task_path("pendulum"));
  ASSERT_TRUE(env.ok()) << env.error;
  const Eigen::VectorXd& expected = env.env->reset(1234);
  ASSERT_EQ(reset.response.observation.data.size(), 3u);
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(reset.response.observation.data[i], expected[i]);

  ros::WallDuration(0.5).sleep();
  std::lock_guard<std::mutex> lock(recorder.mutex);
  ASSERT_GT(recorder.clock.size(), clock_before_reset + 10);
  for (std::size_t i = 1; i < recorder.clock.size(); ++i) {
    ASSERT_GT(recorder.clock[i], recorder.clock[i - 1]) << "clock went back at message " << i;
  }
  // the interrupted episode was reported as "reset"
  bool found = false;
  for (const auto& result : recorder.results)
    found |= result.termination_reason == "reset";
  EXPECT_TRUE(found);
}

TEST(SimNode, PauseStepUnpause) {
  std_srvs::Trigger trigger;
  adr_imitation::Step step;
  step.request.steps = 5;
  ASSERT_TRUE(ros::service::call("/adr_sim/step", step));
  EXPECT_FALSE(step.response.success);
  EXPECT_EQ(step.response.message, "~step works only while paused (call ~pause first)");

  ASSERT_TRUE(ros::service::call("/adr_sim/pause", trigger));
  EXPECT_TRUE(trigger.response.success);
  ros::WallDuration(0.2).sleep();
  const long paused_at = recorder.observations;
  ros::WallDuration(0.3).sleep();
  EXPECT_EQ(recorder.observations, paused_at) << "observations kept coming while paused";

  ASSERT_TRUE(ros::service::call("/adr_sim/step", step));
  EXPECT_TRUE(step.response.success) << step.response.message;
  EXPECT_EQ(step.response.steps_done, 5u);
  EXPECT_TRUE(wait_for([&] { return recorder.observations >= paused_at + 5; }, 2.0));

  ASSERT_TRUE(ros::service::call("/adr_sim/unpause", trigger));
  EXPECT_TRUE(trigger.response.success);
  EXPECT_TRUE(wait_for([&] { return recorder.observations > paused_at + 100; }, 5.0));
}

void on_result(const adr_imitation::EpisodeResult::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(recorder.mutex);
  recorder.results.push_back(*msg);
}
void on_clock(const rosgraph_msgs::Clock::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(recorder.mutex);
  recorder.clock.push_back(msg->clock);
}
void on_observation(const adr_imitation::Observation::ConstPtr&) {
  ++recorder.observations;
}
void on_joints(const sensor_msgs::JointState::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(recorder.mutex);
  recorder.joints = *msg;
}
void on_markers(const visualization_msgs::MarkerArray::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(recorder.mutex);
  recorder.markers = msg->markers.size();
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "sim_node_rostest");
  ros::NodeHandle node;
  auto s1 = node.subscribe("adr/episode_result", 100, on_result);
  auto s2 = node.subscribe("/clock", 10000, on_clock);
  auto s3 = node.subscribe("adr/observation", 10000, on_observation);
  auto s4 = node.subscribe("joint_states", 10, on_joints);
  auto s5 = node.subscribe("adr/sim/markers", 10, on_markers);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  // the node starts paused: unpause once our subscribers are connected
  const bool connected = wait_for(
      [&] {
        return s1.getNumPublishers() > 0 && s2.getNumPublishers() > 0 &&
               s3.getNumPublishers() > 0 && s4.getNumPublishers() > 0;
      },
      20.0);
  std_srvs::Trigger unpause;
  if (!connected || !ros::service::waitForService("/adr_sim/unpause", ros::Duration(20)) ||
      !ros::service::call("/adr_sim/unpause", unpause)) {
    ADD_FAILURE() << "the sim node did not come up";
  }
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
