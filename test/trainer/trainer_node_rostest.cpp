// The trainer node through ROS: ~retrain produces a model and announces it on ~model_updates
// while ~progress reports phases; a concurrent request is refused as busy; ~cancel stops a
// training and leaves no file; a bad request is answered with the bag's error.
#include <adr_imitation/Retrain.h>
#include <adr_imitation/TrainingProgress.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

#include "adr_imitation/core/model_file.h"

namespace {

std::string g_dir;

int run(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Watcher {
  std::mutex mutex;
  std::vector<adr_imitation::TrainingProgress> progress;
  std::vector<std::string> models;
  void on_progress(const adr_imitation::TrainingProgress::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    progress.push_back(*msg);
  }
  void on_model(const std_msgs::String::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    models.push_back(msg->data);
  }
  std::string last_state() {
    std::lock_guard<std::mutex> lock(mutex);
    return progress.empty() ? "" : progress.back().state;
  }
};

// waits (wall time) until `condition` holds
template <typename Condition>
bool wait_for(Condition condition, double seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::WallTime::now() < end) {
    if (condition())
      return true;
    ros::WallDuration(0.01).sleep();
  }
  return condition();
}

adr_imitation::Retrain make_request(const std::string& output, std::vector<std::string> overrides) {
  adr_imitation::Retrain srv;
  srv.request.demonstration_bags = {g_dir + "/demo.bag"};
  srv.request.suboptimal_bags = {g_dir + "/sub.bag"};
  srv.request.output_path = output;
  srv.request.config_overrides = std::move(overrides);
  return srv;
}

TEST(TrainerNode, RetrainProgressBusyAndModelUpdate) {
  ros::NodeHandle nh;
  Watcher watcher;
  auto progress_sub = nh.subscribe("/adr_trainer/progress", 100, &Watcher::on_progress, &watcher);
  auto model_sub = nh.subscribe("/adr_trainer/model_updates", 10, &Watcher::on_model, &watcher);
  ASSERT_TRUE(ros::service::waitForService("/adr_trainer/retrain", ros::Duration(20)));
  ASSERT_TRUE(wait_for([&] { return watcher.last_state() == "idle"; }, 10));

  const std::string model = g_dir + "/model.adr";
  adr_imitation::Retrain first =
      make_request(model, {"vae_steps=1500", "policy_steps=1500", "progress_interval=50"});
  std::atomic<bool> answered{false};
  bool called = false;
  std::thread caller([&] {
    called = ros::service::call("/adr_trainer/retrain", first);
    answered = true;
  });
  ASSERT_TRUE(wait_for([&] { return watcher.last_state() == "training"; }, 30));
  // a second request while the first runs
  adr_imitation::Retrain second = make_request(g_dir + "/other.adr", {});
  ASSERT_TRUE(ros::service::call("/adr_trainer/retrain", second));
  EXPECT_FALSE(second.response.success);
  EXPECT_EQ(second.response.message.rfind("busy: a training is running", 0), 0u)
      << second.response.message;
  caller.join();
  ASSERT_TRUE(called);
  ASSERT_TRUE(first.response.success) << first.response.message;
  EXPECT_EQ(first.response.model_path, model);
  EXPECT_FALSE(first.response.metric_names.empty());
  EXPECT_FALSE(std::filesystem::exists(g_dir + "/other.adr"));

  adr_imitation::core::Model loaded;
  EXPECT_TRUE(adr_imitation::core::load_model(model, &loaded).ok);
  ASSERT_TRUE(wait_for(
      [&] {
        std::lock_guard<std::mutex> lock(watcher.mutex);
        return !watcher.models.empty();
      },
      10));
  ASSERT_TRUE(wait_for([&] { return watcher.last_state() == "succeeded"; }, 5));
  std::lock_guard<std::mutex> lock(watcher.mutex);
  EXPECT_EQ(watcher.models.back(), model);
  std::set<std::string> phases;
  int training = 0;
  for (const auto& p : watcher.progress) {
    if (p.state == "training") {
      ++training;
      phases.insert(p.phase);
      EXPECT_EQ(p.loss_names.size(), p.loss_values.size());
      EXPECT_GE(p.fraction, 0.0);
      EXPECT_LE(p.fraction, 1.0);
    }
  }
  EXPECT_GE(training, 3);
  EXPECT_TRUE(phases.count("vae_expert") || phases.count("vae_suboptimal")) << phases.size();
  EXPECT_TRUE(watcher.progress.back().has_weight_statistics);
  EXPECT_GT(watcher.progress.back().weight_separation_auc, 0.5);
}

TEST(TrainerNode, CancelLeavesNoFile) {
  ros::NodeHandle nh;
  Watcher watcher;
  auto progress_sub = nh.subscribe("/adr_trainer/progress", 100, &Watcher::on_progress, &watcher);
  ASSERT_TRUE(ros::service::waitForService("/adr_trainer/retrain", ros::Duration(20)));
  std_srvs::Trigger cancel;
  ASSERT_TRUE(ros::service::call("/adr_trainer/cancel", cancel));
  EXPECT_FALSE(cancel.response.success);  // nothing running

  const std::string model = g_dir + "/cancelled.adr";
  adr_imitation::Retrain srv = make_request(model, {"vae_steps=1000000"});
  srv.request.return_immediately = true;
  ASSERT_TRUE(ros::service::call("/adr_trainer/retrain", srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_EQ(srv.response.message, "started");
  ASSERT_TRUE(wait_for([&] { return watcher.last_state() == "training"; }, 30));
  ASSERT_TRUE(ros::service::call("/adr_trainer/cancel", cancel));
  EXPECT_TRUE(cancel.response.success) << cancel.response.message;
  ASSERT_TRUE(wait_for([&] { return watcher.last_state() == "cancelled"; }, 20));
  EXPECT_FALSE(std::filesystem::exists(model));
  for (const auto& entry : std::filesystem::directory_iterator(g_dir))
    EXPECT_EQ(entry.path().string().find("cancelled.adr"), std::string::npos) << entry.path();

  // a bad request is answered with the cause, and the node is not left busy
  adr_imitation::Retrain bad = make_request(g_dir + "/bad.adr", {});
  bad.request.demonstration_bags = {g_dir + "/missing.bag"};
  ASSERT_TRUE(ros::service::call("/adr_trainer/retrain", bad));
  EXPECT_FALSE(bad.response.success);
  EXPECT_NE(bad.response.message.find("bag '" + g_dir + "/missing.bag': cannot open"),
            std::string::npos)
      << bad.response.message;
  adr_imitation::Retrain typo = make_request(g_dir + "/bad.adr", {"vae_stepz=1"});
  ASSERT_TRUE(ros::service::call("/adr_trainer/retrain", typo));
  EXPECT_FALSE(typo.response.success);
  EXPECT_NE(typo.response.message.find("vae_stepz"), std::string::npos) << typo.response.message;
  EXPECT_FALSE(std::filesystem::exists(g_dir + "/bad.adr"));
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "trainer_node_rostest");
  char pattern[] = "/tmp/adr_trainer_rostest_XXXXXX";
  g_dir = mkdtemp(pattern);
  if (run(std::string(COLLECT_BIN) + " --task reacher --behaviour expert --episodes 3 --seed 0 " +
          "--no-tf --max-episode-steps 100 --output " + g_dir + "/demo.bag") != 0 ||
      run(std::string(COLLECT_BIN) + " --task reacher --behaviour mixture --episodes 6 " +
          "--seed 50 --no-tf --max-episode-steps 100 --output " + g_dir + "/sub.bag") != 0) {
    std::fprintf(stderr, "collect failed\n");
    return 1;
  }
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  std::filesystem::remove_all(g_dir);
  return result;
}
