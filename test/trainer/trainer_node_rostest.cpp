// The trainer node through ROS: ~retrain produces a model and announces it on ~model_updates
// while ~progress reports phases; a concurrent request is refused as busy; ~cancel stops a
// training and leaves no file; a bad request is answered with the bag's error. The ~train
// action: feedback, result (unique metric names), cancel, busy, and bad goals REJECTED with
// their exact cause (missing bag, not a bag, output folder unwritable or missing, a folder as
// output, a data spec that does not parse). A relative output path is answered absolute.
// Corrupted compressed bags are answered with their error while the node stays up.
#include <actionlib/client/simple_action_client.h>
#include <adr_imitation/Retrain.h>
#include <adr_imitation/TrainAction.h>
#include <adr_imitation/TrainingProgress.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Log.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "../common/wait_for.h"
#include "adr_imitation/core/model_file.h"

namespace {

using adr_imitation::test_support::wait_for;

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
  // the trainer's log lines: a cancel the user asked for is logged as INFO, not as an error
  std::mutex log_mutex;
  std::vector<rosgraph_msgs::Log> log;
  auto log_sub = nh.subscribe<rosgraph_msgs::Log>("/rosout", 100,
                                                  [&](const rosgraph_msgs::Log::ConstPtr& line) {
                                                    std::lock_guard<std::mutex> lock(log_mutex);
                                                    if (line->name == "/adr_trainer")
                                                      log.push_back(*line);
                                                  });
  // connected to the trainer's /rosout (and this process's own) before the training starts:
  // log lines are not latched
  ASSERT_TRUE(wait_for([&] { return log_sub.getNumPublishers() >= 2; }, 10));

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
  const auto cancel_line = [&]() -> std::optional<rosgraph_msgs::Log> {
    std::lock_guard<std::mutex> lock(log_mutex);
    for (const auto& line : log) {
      if (line.msg.find("adr trainer: cancelled") == 0)
        return line;
    }
    return std::nullopt;
  };
  ASSERT_TRUE(wait_for([&] { return cancel_line().has_value(); }, 10));
  EXPECT_EQ(cancel_line()->level, rosgraph_msgs::Log::INFO) << cancel_line()->msg;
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

// ~train: feedback while it runs, the model and summary in the result
TEST(TrainerNode, TrainActionGivesFeedbackAndTheModelInItsResult) {
  actionlib::SimpleActionClient<adr_imitation::TrainAction> client("/adr_trainer/train", false);
  ASSERT_TRUE(client.waitForServer(ros::Duration(30)));
  std::mutex mutex;
  std::vector<adr_imitation::TrainFeedback> feedback;
  adr_imitation::TrainGoal goal;
  goal.demonstration_bags = {g_dir + "/demo.bag"};
  goal.suboptimal_bags = {g_dir + "/sub.bag"};
  goal.output_path = g_dir + "/action.adr";
  goal.config_overrides = {"vae_steps=1500", "policy_steps=1500", "progress_interval=50"};
  client.sendGoal(goal, {}, {}, [&](const adr_imitation::TrainFeedbackConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    feedback.push_back(*msg);
  });
  ASSERT_TRUE(client.waitForResult(ros::Duration(120)));
  EXPECT_EQ(client.getState(), actionlib::SimpleClientGoalState::SUCCEEDED);
  const auto result = client.getResult();
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->success) << result->message;
  EXPECT_EQ(result->status, "succeeded");
  EXPECT_EQ(result->model_path, goal.output_path);
  EXPECT_NE(result->summary.find("weights"), std::string::npos) << result->summary;
  // the settings against the node's preset (the closest to its configuration) and the weight
  // per bag, as adr_train reports them
  EXPECT_NE(result->summary.find("  hyperparameters: preset quick, 2 differ from it:\n"
                                 "    vae_steps = 1500 (default 600)\n"
                                 "    progress_interval = 50 (default 100)\n"),
            std::string::npos)
      << result->summary;
  EXPECT_NE(result->summary.find("  weight share by bag (of the total regression weight):\n"),
            std::string::npos)
      << result->summary;
  EXPECT_EQ(result->metric_names.size(), result->metric_values.size());
  EXPECT_FALSE(result->metric_names.empty());
  std::set<std::string> names;
  for (const std::string& name : result->metric_names)
    EXPECT_TRUE(names.insert(name).second) << "metric " << name << " twice in the result";
  EXPECT_EQ(names.count("weights/separation_auc"), 1u);
  adr_imitation::core::Model loaded;
  EXPECT_TRUE(adr_imitation::core::load_model(goal.output_path, &loaded).ok);
  std::lock_guard<std::mutex> lock(mutex);
  std::set<std::string> phases;
  for (const auto& msg : feedback) {
    if (msg.state == "training")
      phases.insert(msg.phase);
    EXPECT_EQ(msg.loss_names.size(), msg.loss_values.size());
    EXPECT_GE(msg.elapsed, 0.0);
  }
  EXPECT_FALSE(phases.empty()) << feedback.size() << " feedback messages";
}

// cancelling the goal cancels the training: PREEMPTED, no file; a goal while a service request
// trains is rejected as busy; a bad goal is rejected with its cause
TEST(TrainerNode, TrainActionCancelBusyAndBadGoals) {
  ros::NodeHandle nh;
  Watcher watcher;
  auto progress_sub = nh.subscribe("/adr_trainer/progress", 100, &Watcher::on_progress, &watcher);
  actionlib::SimpleActionClient<adr_imitation::TrainAction> client("/adr_trainer/train", false);
  ASSERT_TRUE(client.waitForServer(ros::Duration(30)));
  adr_imitation::TrainGoal goal;
  goal.demonstration_bags = {g_dir + "/demo.bag"};
  goal.suboptimal_bags = {g_dir + "/sub.bag"};
  goal.output_path = g_dir + "/preempted.adr";
  goal.config_overrides = {"vae_steps=1000000"};
  client.sendGoal(goal);
  ASSERT_TRUE(wait_for([&] { return watcher.last_state() == "training"; }, 30));
  client.cancelGoal();
  ASSERT_TRUE(client.waitForResult(ros::Duration(30)));
  EXPECT_EQ(client.getState(), actionlib::SimpleClientGoalState::PREEMPTED);
  ASSERT_TRUE(client.getResult());
  EXPECT_EQ(client.getResult()->status, "cancelled");
  EXPECT_FALSE(client.getResult()->success);
  EXPECT_FALSE(std::filesystem::exists(goal.output_path));

  adr_imitation::Retrain running = make_request(g_dir + "/running.adr", {"vae_steps=1000000"});
  running.request.return_immediately = true;
  ASSERT_TRUE(ros::service::call("/adr_trainer/retrain", running));
  ASSERT_TRUE(running.response.success) << running.response.message;
  goal.output_path = g_dir + "/busy.adr";
  client.sendGoal(goal);
  ASSERT_TRUE(client.waitForResult(ros::Duration(30)));
  EXPECT_EQ(client.getState(), actionlib::SimpleClientGoalState::REJECTED);
  EXPECT_EQ(client.getState().getText().rfind("busy: a training is running", 0), 0u)
      << client.getState().getText();
  std_srvs::Trigger cancel;
  ASSERT_TRUE(ros::service::call("/adr_trainer/cancel", cancel));
  ASSERT_TRUE(wait_for([&] { return watcher.last_state() == "cancelled"; }, 30));

  goal.config_overrides = {"vae_stepz=1"};
  client.sendGoal(goal);
  ASSERT_TRUE(client.waitForResult(ros::Duration(30)));
  EXPECT_EQ(client.getState(), actionlib::SimpleClientGoalState::REJECTED);
  ASSERT_TRUE(client.getResult());
  EXPECT_NE(client.getResult()->message.find("vae_stepz"), std::string::npos)
      << client.getResult()->message;
  EXPECT_FALSE(std::filesystem::exists(g_dir + "/busy.adr"));
}

// What can be checked before a training starts is: a bad goal ends REJECTED (not accepted and
// then ABORTED) and a bad ~retrain call is answered at once, both with the cause
TEST(TrainerNode, BadGoalsAndRequestsAreRejectedWithTheirCause) {
  actionlib::SimpleActionClient<adr_imitation::TrainAction> client("/adr_trainer/train", false);
  ASSERT_TRUE(client.waitForServer(ros::Duration(30)));
  ASSERT_TRUE(ros::service::waitForService("/adr_trainer/retrain", ros::Duration(20)));
  struct Bad {
    std::vector<std::string> demonstration_bags;
    std::string data_spec, output_path, message;
  };
  std::ofstream(g_dir + "/text.bag") << "this is not a bag, only some text\n";
  const std::vector<Bad> cases = {
      {{g_dir + "/missing.bag"},
       "",
       g_dir + "/rejected.adr",
       "bad request: bag '" + g_dir + "/missing.bag': cannot open: No such file or directory"},
      {{g_dir + "/text.bag"},
       "",
       g_dir + "/rejected.adr",
       "bad request: bag '" + g_dir +
           "/text.bag': not a rosbag (no '#ROSBAG V2.0' line at the start)"},
      {{},
       "",
       "/proc/sys/rejected.adr",
       "bad request: output directory '/proc/sys' is not writable"},
      {{},
       "",
       g_dir + "/no_such_folder/rejected.adr",
       "bad request: output directory '" + g_dir + "/no_such_folder' does not exist"},
      {{}, "", g_dir, "bad request: output path '" + g_dir + "' is a directory, not a file"},
      {{},
       "observation: []\naction: {topic: /a, type: adr_imitation/Action}",
       g_dir + "/rejected.adr",
       "bad request: data spec: observation: must be a non-empty list of sources"},
  };
  for (const Bad& bad : cases) {
    adr_imitation::TrainGoal goal;
    goal.demonstration_bags = bad.demonstration_bags.empty()
                                  ? std::vector<std::string>{g_dir + "/demo.bag"}
                                  : bad.demonstration_bags;
    goal.suboptimal_bags = {g_dir + "/sub.bag"};
    goal.data_spec = bad.data_spec;
    goal.output_path = bad.output_path;
    goal.config_overrides = {"vae_steps=30", "policy_steps=30"};
    client.sendGoal(goal);
    ASSERT_TRUE(client.waitForResult(ros::Duration(30))) << bad.message;
    EXPECT_EQ(client.getState(), actionlib::SimpleClientGoalState::REJECTED) << bad.message;
    EXPECT_EQ(client.getState().getText(), bad.message);
    ASSERT_TRUE(client.getResult());
    EXPECT_EQ(client.getResult()->message, bad.message);
    EXPECT_EQ(client.getResult()->status, "rejected");
    EXPECT_FALSE(client.getResult()->success);

    adr_imitation::Retrain srv = make_request(bad.output_path, goal.config_overrides);
    srv.request.demonstration_bags = goal.demonstration_bags;
    srv.request.data_spec = bad.data_spec;
    srv.request.return_immediately = true;  // answered at once all the same, not "started"
    ASSERT_TRUE(ros::service::call("/adr_trainer/retrain", srv));
    EXPECT_FALSE(srv.response.success) << bad.message;
    EXPECT_EQ(srv.response.message, bad.message);
  }
  EXPECT_FALSE(std::filesystem::exists(g_dir + "/rejected.adr"));
}

// a relative output_path is taken from ~output_dir, and the answer gives the absolute path
TEST(TrainerNode, ARelativeOutputPathIsAnsweredAbsolute) {
  ASSERT_TRUE(ros::service::waitForService("/adr_trainer/retrain", ros::Duration(20)));
  std::string output_dir;
  ASSERT_TRUE(ros::param::get("/adr_trainer/output_dir", output_dir));
  const std::string model = output_dir + "/relative.adr";
  adr_imitation::Retrain srv = make_request("relative.adr", {"vae_steps=30", "policy_steps=30"});
  ASSERT_TRUE(ros::service::call("/adr_trainer/retrain", srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_EQ(srv.response.message, "wrote " + model);
  EXPECT_EQ(srv.response.model_path, model);
  adr_imitation::core::Model loaded;
  EXPECT_TRUE(adr_imitation::core::load_model(model, &loaded).ok);
  std::filesystem::remove_all(output_dir);
}

// corrupted copies of a compressed bag: each call is answered (with the bag's error, or a model
// when the damage happened to be harmless) and the node stays up
TEST(TrainerNode, CorruptedCompressedBagsAreAnsweredAndTheNodeSurvives) {
  ASSERT_TRUE(ros::service::waitForService("/adr_trainer/retrain", ros::Duration(20)));
  const rosbag::compression::CompressionType kinds[] = {rosbag::compression::LZ4,
                                                        rosbag::compression::BZ2};
  int errors = 0;
  for (int kind = 0; kind < 2; ++kind) {
    const std::string compressed = g_dir + "/compressed_" + std::to_string(kind) + ".bag";
    {
      rosbag::Bag in(g_dir + "/demo.bag", rosbag::bagmode::Read);
      rosbag::Bag out(compressed, rosbag::bagmode::Write);
      out.setCompression(kinds[kind]);
      out.setChunkThreshold(8192);
      for (const rosbag::MessageInstance& m : rosbag::View(in))
        out.write(m.getTopic(), m.getTime(), m);
    }
    std::string bytes;
    {
      std::ifstream file(compressed, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(file), {});
    }
    std::mt19937 rng(17 + kind);
    for (int copy = 0; copy < 6; ++copy) {
      std::string damaged = bytes;
      std::uniform_int_distribution<std::size_t> where(4096, damaged.size() - 1);
      for (int k = 0; k < 8; ++k)
        damaged[where(rng)] = static_cast<char>(rng());
      const std::string path = g_dir + "/damaged.bag";
      std::ofstream(path, std::ios::binary | std::ios::trunc) << damaged;
      adr_imitation::Retrain srv =
          make_request(g_dir + "/damaged.adr", {"vae_steps=30", "policy_steps=30"});
      srv.request.demonstration_bags = {path};
      srv.request.suboptimal_bags = {};
      ASSERT_TRUE(ros::service::call("/adr_trainer/retrain", srv))
          << "the node died on copy " << copy << " of compression " << kind;
      if (!srv.response.success) {
        ++errors;
        EXPECT_NE(srv.response.message.find(path), std::string::npos) << srv.response.message;
      }
    }
  }
  EXPECT_GT(errors, 0);
  adr_imitation::Retrain after =
      make_request(g_dir + "/after.adr", {"vae_steps=30", "policy_steps=30"});
  ASSERT_TRUE(ros::service::call("/adr_trainer/retrain", after));
  EXPECT_TRUE(after.response.success) << after.response.message;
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
