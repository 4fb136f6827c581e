// Bag replay: bags collected from the simulator with `collect` are ingested with the default
// data spec, a tiny model is trained on them in-process and loaded into the server, then the
// demonstration bag's observations are played with `rosbag play --clock`; every observation
// must be answered with exactly the action in-process inference gives for it.
#include <adr_imitation/Action.h>
#include <adr_imitation/LoadPolicy.h>
#include <adr_imitation/Observation.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cstdlib>
#include <functional>
#include <map>
#include <mutex>

#include "../common/wait_for.h"
#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/core/trainer.h"
#include "adr_imitation/ingest/bag_ingest.h"

namespace adr_imitation {
namespace {

using test_support::wait_for;

int run(const std::string& command) {
  // Debian's python must run the rosbag CLI (a pyenv python3 lacks the ROS modules)
  return std::system(("PATH=/usr/sbin:/usr/bin:/sbin:/bin:$PATH " + command).c_str());
}

TEST(ServeBagReplay, ServedActionsEqualInProcessInference) {
  char pattern[] = "/tmp/serve_bag_XXXXXX";
  const std::string dir = mkdtemp(pattern);
  const std::string demo_bag = dir + "/demo.bag", mixed_bag = dir + "/mixed.bag";
  ASSERT_EQ(run(std::string(COLLECT_BIN) +
                " --task pendulum --behaviour noisy_expert --episodes 2 --seed 1 "
                "--max-episode-steps 100 --no-tf --output " +
                demo_bag + " > /dev/null"),
            0);
  ASSERT_EQ(run(std::string(COLLECT_BIN) +
                " --task pendulum --behaviour mixture --episodes 4 --seed 10 "
                "--max-episode-steps 100 --no-tf --output " +
                mixed_bag + " > /dev/null"),
            0);

  // the training pipeline on the bags, with the simulator's data spec
  const ingest::IngestionResult ingested =
      ingest::ingest_bags(ingest::default_data_spec(), {demo_bag}, {mixed_bag});
  ASSERT_TRUE(ingested.ok) << ingested.error;
  core::TrainerConfig config = core::TrainerConfig::quick();
  config.vae_hidden = {32, 32};
  config.vae_steps = 150;
  config.policy_hidden = {32, 32};
  config.policy_steps = 200;
  core::TrainingResult trained = core::train(ingested.dataset, config);
  ASSERT_TRUE(trained.ok()) << trained.message;
  trained.model.data_spec = ingest::to_yaml(ingested.resolved_spec);
  const std::string model_path = dir + "/pendulum.adrmodel";
  ASSERT_TRUE(core::save_model(model_path, trained.model).ok);

  // what the server receives and answers
  ros::NodeHandle node;
  std::mutex mutex;
  std::map<ros::Time, std::vector<double>> observations, answers;
  ros::Subscriber observation_sub = node.subscribe<adr_imitation::Observation>(
      "/adr/observation", 1000, [&](const adr_imitation::Observation::ConstPtr& msg) {
        std::lock_guard<std::mutex> lock(mutex);
        observations[msg->header.stamp] = msg->data;
      });
  ros::Subscriber action_sub = node.subscribe<adr_imitation::Action>(
      "/served/action", 1000,
      [&](const adr_imitation::Action::ConstPtr& msg) {
        std::lock_guard<std::mutex> lock(mutex);
        answers[msg->observation_stamp] = msg->data;
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::AsyncSpinner spinner(2);
  spinner.start();
  ASSERT_TRUE(ros::service::waitForService("/policy_server/load_policy", ros::Duration(20.0)));
  adr_imitation::LoadPolicy load;
  load.request.path = model_path;
  ASSERT_TRUE(ros::service::call("/policy_server/load_policy", load));
  ASSERT_TRUE(load.response.success) << load.response.message;
  ASSERT_TRUE(wait_for([&] { return action_sub.getNumPublishers() > 0; }, 10.0));

  // 2 episodes x 100 steps of the demonstration bag, played 5x faster than recorded, starting
  // 1 s after advertising so that the subscribers are connected before the first message
  ASSERT_EQ(run("rosbag play --clock -q -d 1 -r 5 --topics /adr/observation -- " + demo_bag), 0);
  ASSERT_TRUE(wait_for(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return observations.size() >= 200 && answers.size() >= observations.size();
      },
      10.0));

  const core::PolicyRuntime runtime(trained.model);
  Eigen::VectorXd action(runtime.action_dim());
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(observations.size(), 200u);
  for (const auto& [stamp, values] : observations) {
    const auto answer = answers.find(stamp);
    ASSERT_NE(answer, answers.end()) << "no answer to the observation stamped " << stamp;
    runtime.act(values.data(), action.data());
    ASSERT_EQ(answer->second.size(), static_cast<std::size_t>(action.size()));
    for (int i = 0; i < action.size(); ++i)
      EXPECT_EQ(answer->second[i], action(i)) << "stamp " << stamp << " value " << i;
  }
}

}  // namespace
}  // namespace adr_imitation

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "serve_bag_replay_rostest");
  ros::NodeHandle node;
  return RUN_ALL_TESTS();
}
