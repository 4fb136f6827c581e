// One training job from bags (ingest::run_training_job(), the job of adr_train and the trainer
// node): a relative output path is answered and written as an absolute one; the report and
// every CSV beside the model name it by the CRC-32 of the model file; the model's metric names
// are unique; the checks that run before ingestion give their exact causes; the summary lists
// the hyperparameters that differ from the preset and the weight shares of bags and episodes.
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

// the preset and every hyperparameter that differs from it, in the summary (printed and in the
// report) and the preset in the model's training config
TEST_F(TrainingJob, TheSummaryListsEveryHyperparameterThatDiffersFromThePreset) {
  TrainingRequest job = request(dir_ + "/settings.adr");
  job.preset = "quick";
  job.config.weight_temperature = 4;
  const TrainingOutcome outcome = run_training_job(job);
  ASSERT_TRUE(outcome.ok()) << outcome.message;
  EXPECT_EQ(outcome.preset, "quick");
  const std::string block =
      "  hyperparameters: preset quick, 4 differ from it:\n"
      "    vae_steps = 40 (default 600)\n"
      "    weight_temperature = 4 (default 1)\n"
      "    policy_steps = 40 (default 1500)\n"
      "    progress_interval = 20 (default 100)\n";
  EXPECT_NE(outcome.summary.find(block), std::string::npos) << outcome.summary;
  EXPECT_NE(read_bytes(outcome.report_path).find(block), std::string::npos);
  // the temperature the weights used, and where it came from
  EXPECT_NE(outcome.summary.find("  weight temperature: 4 (weight_temperature)\n"),
            std::string::npos)
      << outcome.summary;
  core::Model model;
  ASSERT_TRUE(core::load_model(outcome.model_path, &model).ok);
  ASSERT_FALSE(model.training_config.empty());
  EXPECT_EQ(model.training_config.back(), (std::pair<std::string, std::string>{"preset", "quick"}));

  // without a preset named, the closest one; a number in its shortest form
  job.preset.clear();
  job.config.policy_learning_rate = 0.0005;
  job.output_path = dir_ + "/closest.adr";
  const TrainingOutcome closest = run_training_job(job);
  ASSERT_TRUE(closest.ok()) << closest.message;
  EXPECT_EQ(closest.preset, "quick");
  EXPECT_NE(closest.summary.find("    policy_learning_rate = 0.0005 (default 0.001)\n"),
            std::string::npos)
      << closest.summary;
  job = request(dir_ + "/none.adr");
  job.preset = "fast";
  EXPECT_EQ(check_training_request(job),
            "training config: unknown preset 'fast' (default, reference, quick)");
}

// the preset a configuration was made from: the last one applied, or the closest
TEST(TrainingPreset, TheLastPresetAppliedOrTheClosestOne) {
  core::TrainerConfig config;
  std::string preset = "default";
  EXPECT_EQ(apply_overrides({"seed=3"}, &config, &preset), "");
  EXPECT_EQ(preset, "default");
  EXPECT_EQ(apply_overrides({"preset=quick", "seed=3"}, &config, &preset), "");
  EXPECT_EQ(preset, "quick");
  EXPECT_EQ(parse_training_config("seed: 2\npreset: reference\n", &config, &preset), "");
  EXPECT_EQ(preset, "reference");
  EXPECT_EQ(closest_preset(core::TrainerConfig::product_default()), "default");
  EXPECT_EQ(closest_preset(core::TrainerConfig::reference()), "reference");
  core::TrainerConfig quick = core::TrainerConfig::quick();
  quick.seed = 5;
  quick.policy_steps = 100;
  EXPECT_EQ(closest_preset(quick), "quick");
}

// the weight per bag and per episode for every algorithm with per-sample weights
TEST_F(TrainingJob, TheSummaryGivesTheWeightSharesOfBagsAndEpisodes) {
  for (const core::Algorithm algorithm :
       {core::Algorithm::kAdrNoAde, core::Algorithm::kDwbc, core::Algorithm::kDemoDice}) {
    const std::string name = core::algorithm_name(algorithm);
    TrainingRequest job = request(dir_ + "/shares_" + name + ".adr");
    job.config.algorithm = algorithm;
    job.config.demodice_steps = 40;
    const TrainingOutcome outcome = run_training_job(job);
    ASSERT_TRUE(outcome.ok()) << name << ": " << outcome.message;
    const WeightShares& shares = outcome.shares;
    ASSERT_EQ(shares.bags.size(), 2u) << name;
    EXPECT_EQ(shares.bags[0].samples, 200) << name;
    EXPECT_EQ(shares.bags[1].samples, 300) << name;
    EXPECT_NEAR(shares.bags[0].share + shares.bags[1].share, 1.0, 1e-9) << name;
    ASSERT_EQ(shares.episodes.size(), 10u) << name;  // 4 + 6 episodes of 50 pairs
    double total = 0.0;
    for (const WeightShare& episode : shares.episodes) {
      EXPECT_EQ(episode.samples, 50) << name;
      total += episode.share;
    }
    EXPECT_NEAR(total, 1.0, 1e-9) << name;
    EXPECT_EQ(shares.episodes[4].bag, 1u);
    EXPECT_EQ(shares.episodes[4].episode, 0);
    EXPECT_DOUBLE_EQ(shares.episodes[4].start, 1.0);
    const std::string& summary = outcome.summary;
    EXPECT_NE(summary.find("  weights: mean "), std::string::npos) << name << "\n" << summary;
    EXPECT_NE(summary.find("  weight share by bag (of the total regression weight):\n"
                           "    demonstration bag '" +
                           dir_ + "/demo.bag': "),
              std::string::npos)
        << name << "\n"
        << summary;
    EXPECT_NE(summary.find("  episodes by mean weight (10 episodes), top 5:\n    bag '"),
              std::string::npos)
        << name << "\n"
        << summary;
    EXPECT_NE(summary.find("  bottom 5:\n    bag '"), std::string::npos) << name;
    EXPECT_NE(summary.find(" episode 0 (t 1.000-1.980, 50 pairs): mean weight "), std::string::npos)
        << name << "\n"
        << summary;
    if (algorithm == core::Algorithm::kDwbc) {
      // every demonstration carries its D* term, larger than any dataset term: the
      // demonstration bag weighs more than its share of the samples
      EXPECT_GT(shares.bags[0].share, 0.4) << summary;
    }
  }
  // BC weighs every sample alike: no shares
  TrainingRequest job = request(dir_ + "/shares_bc.adr");
  job.config.algorithm = core::Algorithm::kBcAll;
  const TrainingOutcome outcome = run_training_job(job);
  ASSERT_TRUE(outcome.ok()) << outcome.message;
  EXPECT_TRUE(outcome.shares.empty());
  EXPECT_EQ(outcome.summary.find("weight share"), std::string::npos) << outcome.summary;
}

// uniform weights give each bag and episode its share of the samples
TEST_F(TrainingJob, UniformWeightsShareAsTheSamplesDo) {
  const IngestionResult ingested =
      ingest_bags(default_data_spec(), {dir_ + "/demo.bag"}, {dir_ + "/sub.bag"});
  ASSERT_TRUE(ingested.ok) << ingested.error;
  const auto samples = static_cast<Eigen::Index>(ingested.dataset.size());
  ASSERT_EQ(samples, 500);
  const WeightShares uniform = weight_shares(ingested.report, ingested.dataset.episode_ids,
                                             Eigen::VectorXf::Constant(samples, 0.7f));
  ASSERT_EQ(uniform.bags.size(), 2u);
  EXPECT_NEAR(uniform.bags[0].share, 0.4, 1e-6);
  EXPECT_NEAR(uniform.bags[1].share, 0.6, 1e-6);
  ASSERT_EQ(uniform.episodes.size(), 10u);
  for (const WeightShare& episode : uniform.episodes) {
    EXPECT_NEAR(episode.share, 0.1, 1e-6);
    EXPECT_NEAR(episode.mean_weight, 0.7, 1e-6);
  }
  const std::string text = describe_weight_shares(ingested.report, uniform);
  EXPECT_NE(text.find("    demonstration bag '" + dir_ +
                      "/demo.bag': 40.0% of the weight, 40.0% of the samples (200), mean weight "
                      "0.7\n"),
            std::string::npos)
      << text;
  // ties keep the dataset's order: the first five episodes on top, the last five below
  EXPECT_NE(text.find("top 5:\n    bag '" + dir_ +
                      "/demo.bag' episode 0 (t 1.000-1.980, 50 pairs): mean weight 0.7, 10.0% of "
                      "the weight\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("bottom 5:\n    bag '" + dir_ + "/sub.bag' episode 1 (t 2.000-2.980"),
            std::string::npos)
      << text;

  // twice the weight on the demonstrations: 400 of 700
  Eigen::VectorXf weights = Eigen::VectorXf::Ones(samples);
  for (Eigen::Index i = 0; i < samples; ++i) {
    if (ingested.dataset.sources[i] == core::Source::kDemonstration)
      weights(i) = 2.0f;
  }
  const WeightShares doubled =
      weight_shares(ingested.report, ingested.dataset.episode_ids, weights);
  EXPECT_NEAR(doubled.bags[0].share, 4.0 / 7.0, 1e-6);
  EXPECT_NEAR(doubled.episodes[0].share, 2.0 / 14.0, 1e-6);
  EXPECT_NEAR(doubled.episodes[9].share, 1.0 / 14.0, 1e-6);
  // weights that do not fit the dataset give none
  EXPECT_TRUE(weight_shares(ingested.report, ingested.dataset.episode_ids,
                            Eigen::VectorXf::Ones(samples - 1))
                  .empty());
  EXPECT_TRUE(
      weight_shares(ingested.report, ingested.dataset.episode_ids, Eigen::VectorXf::Zero(samples))
          .empty());
}

// bc_top ranks every episode by its return: demonstrations without markers have none
TEST_F(TrainingJob, BcTopNeedsAReturnForEveryEpisode) {
  TrainingRequest job = request(dir_ + "/top.adr");
  job.config.algorithm = core::Algorithm::kBcTop;
  EXPECT_EQ(check_training_request(job), "");
  EpisodeSpec per_bag = job.spec.episodes;
  per_bag.split = EpisodeSplit::kPerBag;
  job.spec.demonstration_episodes = per_bag;
  const std::string expected =
      "bc_top ranks every episode by its return, and the demonstration bags' episodes have none: "
      "reward.source episode_return takes the returns from the markers, and "
      "episodes.demonstrations.split is per_bag (split them at the marker topic, or take rewards "
      "from a topic: reward.source topic)";
  EXPECT_EQ(check_training_request(job), expected);
  const TrainingOutcome outcome = run_training_job(job);
  EXPECT_EQ(outcome.status, JobStatus::kBadInput);
  EXPECT_EQ(outcome.message, expected);
  // the other algorithms need no return
  job.config.algorithm = core::Algorithm::kBcDemo;
  EXPECT_EQ(check_training_request(job), "");
}

}  // namespace
}  // namespace adr_imitation::ingest
