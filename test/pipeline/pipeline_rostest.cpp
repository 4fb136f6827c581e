// rostest of the whole pipeline in one launch (launch/pipeline.launch on a tiny configuration):
// the pipeline node collects bags, the trainer node trains behaviour cloning on them, the
// policy server hot-loads the model from the trainer's topic, the simulator runs lockstep
// episodes. This test scores the episodes from /adr/episode_result, asserts the score is far
// above random, and checks that in-process evaluation of the same model file on the same seeds
// gives the same returns.
#include <adr_imitation/EpisodeResult.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <mutex>
#include <vector>

#include "adr_imitation/core/model_file.h"
#include "adr_imitation/eval/experiment.h"
#include "adr_imitation/sim/builtin_tasks.h"

namespace {

TEST(Pipeline, TrainedPolicyScoresFarAboveRandomAndMatchesInProcessEvaluation) {
  ros::NodeHandle node;
  ros::NodeHandle private_node("~");
  int episodes = 3;
  std::string model_path;
  double seed = 900000;
  private_node.param("episodes", episodes, 3);
  private_node.param("seed", seed, 900000.0);
  ASSERT_TRUE(private_node.getParam("model_path", model_path));

  std::mutex mutex;
  std::vector<adr_imitation::EpisodeResult> results;
  ros::Subscriber subscriber = node.subscribe<adr_imitation::EpisodeResult>(
      "adr/episode_result", 10, [&](const adr_imitation::EpisodeResult::ConstPtr& result) {
        std::lock_guard<std::mutex> lock(mutex);
        results.push_back(*result);
      });
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(240.0);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (static_cast<int>(results.size()) >= episodes)
        break;
    }
    ros::WallDuration(0.02).sleep();
  }
  ASSERT_GE(static_cast<int>(results.size()), episodes) << "episodes did not finish in time";

  double ros_score = 0.0;
  for (int i = 0; i < episodes; ++i)
    ros_score += results[i].normalized_score / episodes;
  std::printf("  ROS loop: normalised score %.2f over %d episodes\n", ros_score, episodes);
  EXPECT_GT(ros_score, 60.0);

  // the same model, the same seeds, in-process
  adr_imitation::core::Model model;
  const auto status = adr_imitation::core::load_model(model_path, &model);
  ASSERT_TRUE(status.ok) << status.message;
  auto loaded =
      adr_imitation::sim::Environment::load(adr_imitation::sim::builtin_task_path("pendulum"));
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  const auto summary = adr_imitation::eval::evaluate_model(*loaded.env, model, episodes,
                                                           static_cast<std::uint64_t>(seed));
  for (int i = 0; i < episodes; ++i) {
    EXPECT_EQ(results[i].seed, summary.episodes[i].seed);
    EXPECT_NEAR(results[i].episode_return, summary.episodes[i].episode_return, 1e-6)
        << "episode " << i;
  }
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "pipeline_rostest");
  return RUN_ALL_TESTS();
}
