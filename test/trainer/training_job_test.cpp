// One training job from bags (ingest::run_training_job(), the job of adr_train and the trainer
// node): a relative output path is answered and written as an absolute one; the report and
// every CSV beside the model name it by the CRC-32 of the model file; the model's metric names
// are unique; the checks that run before ingestion give their exact causes.
#include <adr_imitation/Action.h>
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../common/process.h"
#include "adr_imitation/core/model_file.h"
#include "adr_imitation/ingest/training_job.h"

namespace adr_imitation::ingest {
namespace {

using test_support::read_bytes;

// a sim-like bag: `steps` pairs at 50 Hz (observation dim 2, action dim 1) in episodes of 50
void write_bag(const std::string& path, int steps, double gain) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  for (int k = 0; k < steps; ++k) {
    const double t = 1.0 + 0.02 * k;
    adr_imitation::Observation observation;
    observation.header.stamp = ros::Time(t);
    observation.data = {std::sin(0.1 * k), std::cos(0.07 * k)};
    bag.write("/adr/observation", ros::Time(t), observation);
    adr_imitation::Action action;
    action.header.stamp = action.observation_stamp = ros::Time(t);
    action.data = {gain * observation.data[0]};
    bag.write("/adr/action", ros::Time(t), action);
    if (k % 50 == 49) {
      adr_imitation::EpisodeResult result;
      result.header.stamp = ros::Time(t + 0.01);
      result.episode_return = gain;
      bag.write("/adr/episode_result", ros::Time(t + 0.01), result);
    }
  }
}

class TrainingJob : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char pattern[] = "/tmp/adr_training_job_test_XXXXXX";
    dir_ = mkdtemp(pattern);
    write_bag(dir_ + "/demo.bag", 200, 1.0);
    write_bag(dir_ + "/sub.bag", 300, -0.5);
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }

  static TrainingRequest request(const std::string& output) {
    TrainingRequest job;
    job.spec = default_data_spec();
    job.demonstration_bags = {dir_ + "/demo.bag"};
    job.suboptimal_bags = {dir_ + "/sub.bag"};
    job.config = core::TrainerConfig::quick();
    job.config.vae_steps = 40;
    job.config.policy_steps = 40;
    job.config.progress_interval = 20;
    job.output_path = output;
    return job;
  }
  static std::string dir_;
};
std::string TrainingJob::dir_;

TEST_F(TrainingJob, ARelativeOutputIsAnsweredAbsoluteAndEveryFileNamesTheModelsCrc) {
  std::filesystem::create_directory(dir_ + "/work");
  const std::filesystem::path before = std::filesystem::current_path();
  std::filesystem::current_path(dir_ + "/work");
  const TrainingOutcome outcome = run_training_job(request("c3"));
  std::filesystem::current_path(before);
  ASSERT_TRUE(outcome.ok()) << outcome.message;
  const std::string model = dir_ + "/work/c3";
  EXPECT_EQ(outcome.message, "wrote " + model);
  EXPECT_EQ(outcome.model_path, model);
  EXPECT_EQ(outcome.report_path, model + ".report.txt");

  // the CRC-32 of the file written, as the policy server shows it
  const std::string bytes = read_bytes(model);
  ASSERT_FALSE(bytes.empty());
  const std::string crc = core::format_crc32(core::crc32(bytes.data(), bytes.size()));
  EXPECT_EQ(outcome.model_crc32, crc);
  const std::string report = read_bytes(outcome.report_path);
  EXPECT_EQ(report.rfind("model crc32 " + crc + " " + model + "\n", 0), 0u) << report;
  EXPECT_NE(report.find("  model " + model + " (crc32 " + crc + ")\n"), std::string::npos)
      << report;
  ASSERT_EQ(outcome.csv_paths.size(), 4u);  // vae_suboptimal, vae_expert, weights, policy
  for (const std::string& path : outcome.csv_paths) {
    std::istringstream csv(read_bytes(path));
    std::string line;
    ASSERT_TRUE(std::getline(csv, line)) << path;
    EXPECT_EQ(line.substr(line.rfind(',')), ",model_crc32") << path << ": " << line;
    int rows = 0;
    while (std::getline(csv, line)) {
      ++rows;
      EXPECT_EQ(line.substr(line.rfind(',') + 1), crc) << path << ": " << line;
    }
    EXPECT_GT(rows, 0) << path;
  }
  EXPECT_EQ(outcome.csv_paths.back(), model + ".policy.csv");
  EXPECT_EQ(read_bytes(model + ".policy.csv").rfind("step,loss,model_crc32\n20,", 0), 0u);

  // the model's metric names (the trainer node's answer) are unique
  std::set<std::string> names;
  for (const auto& [name, value] : outcome.metrics)
    EXPECT_TRUE(names.insert(name).second) << "metric " << name << " twice";
  EXPECT_EQ(names.count("weights/separation_auc"), 1u);
}

TEST_F(TrainingJob, RequestsAreCheckedBeforeIngestion) {
  const auto problem = [](const TrainingRequest& job) { return check_training_request(job); };
  EXPECT_EQ(problem(request(dir_ + "/ok.adr")), "");
  TrainingRequest job = request(dir_ + "/ok.adr");
  job.suboptimal_bags.push_back(dir_ + "/missing.bag");
  EXPECT_EQ(problem(job), "bag '" + dir_ + "/missing.bag': cannot open: No such file or directory");
  job = request(dir_ + "/ok.adr");
  job.demonstration_bags = {dir_};
  EXPECT_EQ(problem(job), "bag '" + dir_ + "': not a regular file");
  std::ofstream(dir_ + "/text.bag") << "this is not a bag, only some text\n";
  job.demonstration_bags = {dir_ + "/text.bag"};
  EXPECT_EQ(problem(job),
            "bag '" + dir_ + "/text.bag': not a rosbag (no '#ROSBAG V2.0' line at the start)");
  EXPECT_EQ(problem(request(dir_ + "/none/model.adr")),
            "output directory '" + dir_ + "/none' does not exist");
  EXPECT_EQ(problem(request("/proc/sys/model.adr")),
            "output directory '/proc/sys' is not writable");
  EXPECT_EQ(problem(request(dir_)), "output path '" + dir_ + "' is a directory, not a file");
  EXPECT_EQ(problem(request("")), "no output path given for the model");
  job = request(dir_ + "/ok.adr");
  job.config.vae_steps = 0;
  EXPECT_EQ(problem(job), "training config: vae_steps must be > 0 (got 0)");

  // run_training_job() refuses the same way and writes nothing
  job = request(dir_ + "/refused.adr");
  job.demonstration_bags.push_back(dir_ + "/missing.bag");
  const TrainingOutcome outcome = run_training_job(job);
  EXPECT_EQ(outcome.status, JobStatus::kBadInput);
  EXPECT_EQ(outcome.message,
            "bag '" + dir_ + "/missing.bag': cannot open: No such file or directory");
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/refused.adr"));
}

}  // namespace
}  // namespace adr_imitation::ingest
