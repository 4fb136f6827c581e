// A bag recorded the way users record one: `rosbag record` of the simulator's topics while a
// policy node drives it in lockstep under sim time. One observation is answered too slowly, so
// the simulator publishes it again after its lockstep timeout and the policy answers every copy.
// Ingested with the default data spec, the bag has the simulator's episodes, each exactly as
// long as the simulator's EpisodeResult says, and the late copies' answers are not paired.
#include <adr_imitation/Action.h>
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

#include "../common/wait_for.h"
#include "adr_imitation/ingest/bag_ingest.h"
#include "adr_imitation/ingest/data_spec.h"

namespace adr_imitation::ingest {
namespace {

const char* const kTopics[] = {"/adr/observation", "/adr/action", "/adr/episode_result"};

// waits (wall time) until `condition` holds; this test has no spinner, so the wait processes
// the callbacks itself
template <typename Condition>
bool wait_for(Condition condition, double seconds) {
  return test_support::wait_for(
      [&] {
        ros::spinOnce();
        return condition();
      },
      seconds, 0.01);
}

// true when node `name` subscribes to every topic of kTopics (from the master's system state)
bool subscribes_to_all(const std::string& name) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  if (!ros::master::execute("getSystemState", args, result, payload, false))
    return false;
  std::set<std::string> topics;
  XmlRpc::XmlRpcValue& subscribers = payload[1];
  for (int i = 0; i < subscribers.size(); ++i) {
    for (int j = 0; j < subscribers[i][1].size(); ++j) {
      if (static_cast<std::string>(subscribers[i][1][j]) == name)
        topics.insert(static_cast<std::string>(subscribers[i][0]));
    }
  }
  for (const char* topic : kTopics) {
    if (!topics.count(topic))
      return false;
  }
  return true;
}

// The policy: answers every observation it receives (a damping action); the `slow_one`-th
// observation is answered only after `delay` wall seconds.
struct Policy {
  ros::Publisher publisher;
  int received = 0;
  int slow_one = 7;
  double delay = 0.35;
  void on_observation(const adr_imitation::Observation::ConstPtr& msg) {
    if (++received == slow_one)
      ros::WallDuration(delay).sleep();
    adr_imitation::Action action;
    action.header.stamp = ros::Time::now();
    action.observation_stamp = msg->header.stamp;
    action.data = {msg->data.empty() ? 0.0 : -0.5 * msg->data.back()};
    publisher.publish(action);
  }
};

struct Results {
  std::mutex mutex;
  std::vector<std::int64_t> lengths;
  void on_result(const adr_imitation::EpisodeResult::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    lengths.push_back(msg->length);
  }
  std::size_t count() {
    std::lock_guard<std::mutex> lock(mutex);
    return lengths.size();
  }
};

TEST(RecordedBag, RosbagRecordOfALockstepRunIngestsAsTheSimulatorsEpisodes) {
  char pattern[] = "/tmp/adr_recorded_bag_XXXXXX";
  const std::string dir = mkdtemp(pattern);
  const std::string bag = dir + "/recorded.bag";

  // the recorder: Debian's rosbag (its own interpreter, whatever python3 is first on PATH)
  const pid_t recorder = fork();
  ASSERT_GE(recorder, 0);
  if (recorder == 0) {
    setpgid(0, 0);
    execl("/usr/bin/python3", "python3", "/usr/bin/rosbag", "record", "-O", bag.c_str(), kTopics[0],
          kTopics[1], kTopics[2], "__name:=recorder", static_cast<char*>(nullptr));
    _exit(127);
  }
  ASSERT_TRUE(wait_for([] { return subscribes_to_all("/recorder"); }, 30.0))
      << "rosbag record did not subscribe";

  ros::NodeHandle node;
  Policy policy;
  Results results;
  policy.publisher = node.advertise<adr_imitation::Action>("/adr/action", 10);
  ros::Subscriber observations =
      node.subscribe("/adr/observation", 10, &Policy::on_observation, &policy);
  ros::Subscriber episodes =
      node.subscribe("/adr/episode_result", 10, &Results::on_result, &results);
  ASSERT_TRUE(wait_for(
      [&] {
        return policy.publisher.getNumSubscribers() >= 2 && observations.getNumPublishers() > 0;
      },
      30.0));
  std_srvs::Trigger unpause;
  ASSERT_TRUE(ros::service::waitForService("/adr_sim/unpause", ros::Duration(30.0)));
  ASSERT_TRUE(ros::service::call("/adr_sim/unpause", unpause));

  const std::size_t expected_episodes = 3;
  EXPECT_TRUE(wait_for([&] { return results.count() >= expected_episodes; }, 90.0))
      << results.count() << " episodes";
  ros::WallDuration(1.0).sleep();  // the recorder writes what is still queued
  // SIGINT to the group, as Ctrl-C does; the wrapper exits at once, the recorder itself once
  // it has closed the bag (renamed from .bag.active)
  kill(-recorder, SIGINT);
  const bool closed = wait_for(
      [&] { return std::filesystem::exists(bag) && !std::filesystem::exists(bag + ".active"); },
      120.0);
  if (!closed)
    kill(-recorder, SIGKILL);
  waitpid(recorder, nullptr, 0);
  std::string files;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    files += " " + entry.path().filename().string();
  ASSERT_TRUE(std::filesystem::exists(bag))
      << "rosbag record left no closed bag in " << dir << ":" << files;

  const IngestionResult ingested = ingest_bags(default_data_spec(), {bag}, {});
  ASSERT_TRUE(ingested.ok) << ingested.error << "\n" << ingested.report.to_text();
  const BagReport& report = ingested.report.bags[0];
  ASSERT_GE(results.count(), expected_episodes);
  EXPECT_EQ(report.episode_lengths, results.lengths) << ingested.report.to_text();
  EXPECT_GE(report.repeated_answers, 1) << ingested.report.to_text();
  EXPECT_TRUE(report.gap_episodes.empty()) << ingested.report.to_text();
  // only the answer to the first observation of an episode the run stopped before
  EXPECT_LE(report.dropped_no_episode_return, 1);
  EXPECT_EQ(report.total_dropped() - report.dropped_no_episode_return, 0)
      << ingested.report.to_text();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace adr_imitation::ingest

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "recorded_bag_rostest");
  ros::NodeHandle node;
  return RUN_ALL_TESTS();
}
