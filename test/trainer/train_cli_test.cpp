// adr_train end to end on collected simulator bags: the model file is produced, loads, carries
// the data spec, and its policy beats random on the task; the failure cases exit with their
// codes and leave an existing model byte-identical; ADR_GEMM_KERNEL picks the products' kernel;
// the training template covers every key.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "../common/process.h"
#include "adr_imitation/core/gemm.h"
#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/training_job.h"
#include "adr_imitation/sim/behaviour.h"
#include "adr_imitation/sim/builtin_tasks.h"
#include "adr_imitation/sim/rollout.h"

namespace adr_imitation {
namespace {

using adr_imitation::test_support::run;

using adr_imitation::test_support::read_bytes;

// bags shared by all tests of the suite (collected once)
class TrainCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char pattern[] = "/tmp/adr_train_cli_XXXXXX";
    dir_ = mkdtemp(pattern);
    std::string output;
    ASSERT_EQ(run(std::string(COLLECT_BIN) +
                      " --task reacher --behaviour expert --episodes 15 --seed 0 --no-tf "
                      "--output " +
                      dir_ + "/demo.bag",
                  output),
              0)
        << output;
    ASSERT_EQ(run(std::string(COLLECT_BIN) +
                      " --task reacher --behaviour mixture --episodes 12 --seed 100 --no-tf "
                      "--output " +
                      dir_ + "/sub.bag",
                  output),
              0)
        << output;
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }

  std::string train(const std::string& arguments) const {
    return std::string(TRAIN_BIN) + " --demo-bags " + dir_ + "/demo.bag --suboptimal-bags " + dir_ +
           "/sub.bag --preset quick --progress lines " + arguments;
  }
  static std::string dir_;
};
std::string TrainCli::dir_;

double evaluate_model(const core::Model& model, int episodes) {
  auto loaded = sim::Environment::load(sim::builtin_task_path("reacher"));
  EXPECT_TRUE(loaded.ok()) << loaded.error;
  core::PolicyRuntime runtime(model);
  Eigen::VectorXd scratch(runtime.action_dim());
  const sim::Policy policy = [&](const Eigen::VectorXd& observation, Eigen::VectorXd& action) {
    runtime.act(observation, scratch);
    action = scratch.cwiseMax(-1.0).cwiseMin(1.0);
  };
  return sim::evaluate(*loaded.env, policy, episodes, 5000).mean_return;
}

TEST_F(TrainCli, TrainsAModelThatBeatsRandom) {
  const std::string model_path = dir_ + "/model.adr";
  std::string output;
  ASSERT_EQ(run(train("--seed 1 --output " + model_path), output), 0) << output;
  EXPECT_NE(output.find("progress: phase vae_expert step"), std::string::npos) << output;
  EXPECT_NE(output.find("summary\n"), std::string::npos) << output;
  EXPECT_NE(output.find("separation AUC"), std::string::npos) << output;
  for (const char* suffix :
       {".report.txt", ".vae_suboptimal.csv", ".vae_expert.csv", ".weights.csv", ".policy.csv"})
    EXPECT_TRUE(std::filesystem::exists(model_path + suffix)) << suffix;
  EXPECT_EQ(read_bytes(model_path + ".policy.csv").rfind("step,loss,model_crc32\n", 0), 0u);
  EXPECT_NE(read_bytes(model_path + ".report.txt").find("pairs 3000"), std::string::npos);

  core::Model model;
  const core::FileStatus loaded = core::load_model(model_path, &model);
  ASSERT_TRUE(loaded.ok) << loaded.message;
  const ingest::DataSpecResult spec = ingest::parse_data_spec(model.data_spec);
  ASSERT_TRUE(spec.ok) << spec.error << "\n" << model.data_spec;
  EXPECT_EQ(spec.spec.observation[0].dim, model.observation_dim);
  EXPECT_EQ(model.metric("ingest_pairs", -1), 15 * 200 + 12 * 200);

  // the policy against the random behaviour on the same seeds
  auto env = sim::Environment::load(sim::builtin_task_path("reacher"));
  ASSERT_TRUE(env.ok());
  std::string error;
  auto random = sim::make_behaviour("random", *env.env, error);
  ASSERT_TRUE(random) << error;
  const double random_return = sim::evaluate(*env.env, *random, 5, 5000).mean_return;
  const double policy_return = evaluate_model(model, 5);
  // (measured: ADR quick seed 1 about -80, random about -158, the expert about -18)
  EXPECT_GT(policy_return, random_return + 0.25 * std::abs(random_return))
      << "policy " << policy_return << " random " << random_return;
}

TEST_F(TrainCli, SameSeedAndBagsGiveAByteIdenticalModelFile) {
  std::string output;
  const std::string settings =
      "--seed 4 --set vae_steps=50 --set policy_steps=50 --set weight_temperature=4 --output ";
  ASSERT_EQ(run(train(settings + dir_ + "/same_a.adr"), output), 0) << output;
  ASSERT_EQ(run(train(settings + dir_ + "/same_b.adr"), output), 0) << output;
  const std::string a = read_bytes(dir_ + "/same_a.adr");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == read_bytes(dir_ + "/same_b.adr")) << "two runs wrote different model files";
  // every setting that differs from the preset, printed and in the report; the preset in the
  // model
  const std::string settings_block =
      "  hyperparameters: preset quick, 4 differ from it:\n"
      "    seed = 4 (default 0)\n"
      "    vae_steps = 50 (default 600)\n"
      "    weight_temperature = 4 (default 1)\n"
      "    policy_steps = 50 (default 1500)\n";
  EXPECT_NE(output.find(settings_block), std::string::npos) << output;
  EXPECT_NE(read_bytes(dir_ + "/same_b.adr.report.txt").find(settings_block), std::string::npos);
  core::Model model;
  ASSERT_TRUE(core::load_model(dir_ + "/same_b.adr", &model).ok);
  ASSERT_FALSE(model.training_config.empty());
  EXPECT_EQ(model.training_config.back().first, "preset");
  EXPECT_EQ(model.training_config.back().second, "quick");
}

TEST_F(TrainCli, BcTopUsesEpisodeReturnsOfSimBags) {
  std::string output;
  ASSERT_EQ(
      run(train("--algorithm bc_top --set top_fraction=0.3 --output " + dir_ + "/top.adr"), output),
      0)
      << output;
  core::Model model;
  ASSERT_TRUE(core::load_model(dir_ + "/top.adr", &model).ok);
  EXPECT_TRUE(model.dataset_summary.has_rewards);
}

TEST_F(TrainCli, FailuresExitWithTheirCodeAndLeaveTheModelUntouched) {
  const std::string model_path = dir_ + "/keep.adr";
  std::string output;
  ASSERT_EQ(run(train("--algorithm bc_demo --output " + model_path), output), 0) << output;
  const std::string before = read_bytes(model_path);
  ASSERT_FALSE(before.empty());
  std::filesystem::remove(model_path + ".report.txt");

  // bad input: a missing bag
  EXPECT_EQ(
      run(std::string(TRAIN_BIN) + " --demo-bags " + dir_ + "/missing.bag --output " + model_path,
          output),
      2);
  EXPECT_NE(output.find("bag '" + dir_ + "/missing.bag': cannot open: No such file"),
            std::string::npos)
      << output;
  // bad input: an unknown hyperparameter (named)
  EXPECT_EQ(run(train("--set vae_stepz=3 --output " + model_path), output), 2);
  EXPECT_NE(output.find("vae_stepz"), std::string::npos) << output;
  // bad input: a corrupted bag
  {
    std::string bytes = read_bytes(dir_ + "/demo.bag");
    bytes.resize(bytes.size() / 3);
    std::ofstream(dir_ + "/cut.bag", std::ios::binary) << bytes;
  }
  EXPECT_EQ(run(std::string(TRAIN_BIN) + " --demo-bags " + dir_ + "/cut.bag --output " + model_path,
                output),
            2);
  EXPECT_NE(output.find("truncated"), std::string::npos) << output;
  // bad input: a data spec naming a topic the bags lack
  std::ofstream(dir_ + "/spec.yaml")
      << "observation:\n  - {topic: /nope, type: adr_imitation/Observation}\n"
         "action: {topic: /adr/action, type: adr_imitation/Action}\n";
  EXPECT_EQ(run(train("--data-spec " + dir_ + "/spec.yaml --output " + model_path), output), 2);
  EXPECT_NE(output.find("topic '/nope' not found"), std::string::npos) << output;
  // training failure: divergence
  EXPECT_EQ(run(train("--algorithm bc_all --set policy_learning_rate=1e30 --set "
                      "policy_weight_decay=1e30 --output " +
                      model_path),
                output),
            3);
  EXPECT_NE(output.find("training diverged"), std::string::npos) << output;

  EXPECT_EQ(read_bytes(model_path), before);
  EXPECT_FALSE(std::filesystem::exists(model_path + ".report.txt"));
  for (const auto& entry : std::filesystem::directory_iterator(dir_))
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
}

// ADR_GEMM_KERNEL picks the products' kernel (the summary names it); an unknown name is reported
// and the automatic choice kept
TEST_F(TrainCli, TheProductKernelCanBeChosenAndABadChoiceIsReported) {
  const std::string automatic = core::gemm_kernel_name(core::gemm_kernel());
  std::string output;
  ASSERT_EQ(
      run("ADR_GEMM_KERNEL=eigen " + train("--algorithm bc_demo --output " + dir_ + "/eigen.adr"),
          output),
      0)
      << output;
  EXPECT_NE(output.find("threads, products eigen)"), std::string::npos) << output;
  ASSERT_EQ(
      run("ADR_GEMM_KERNEL=sse9 " + train("--algorithm bc_demo --output " + dir_ + "/sse9.adr"),
          output),
      0)
      << output;
  EXPECT_NE(output.find("ADR_GEMM_KERNEL=sse9: unknown (eigen, avx2 or avx512); using " +
                        automatic + "\n"),
            std::string::npos)
      << output;
  EXPECT_NE(output.find("threads, products " + automatic + ")"), std::string::npos) << output;
}

TEST_F(TrainCli, HelpListsExitCodes) {
  std::string output;
  EXPECT_EQ(run(std::string(TRAIN_BIN) + " --help", output), 0);
  EXPECT_NE(output.find("exit codes:"), std::string::npos);
  EXPECT_NE(output.find("2  bad input"), std::string::npos);
  EXPECT_NE(output.find("3  training failed"), std::string::npos);
  EXPECT_EQ(run(std::string(TRAIN_BIN) + " --bogus", output), 2);
}

TEST(TrainingConfig, TemplateListsEveryKeyWithItsDefault) {
  std::ifstream in(std::string(SOURCE_DIR) + "/config/training_template.yaml");
  std::stringstream text;
  text << in.rdbuf();
  core::TrainerConfig config = core::TrainerConfig::quick();
  ASSERT_EQ(ingest::parse_training_config(text.str(), &config), "");
  EXPECT_EQ(config.to_key_values(), core::TrainerConfig::product_default().to_key_values());
  // uncommenting every "# key: value" line gives the defaults too, and covers every key
  std::string uncommented;
  std::istringstream lines(text.str());
  std::string line;
  std::set<std::string> keys;
  const std::regex key_line("^# ([a-z_]+): (.*)$");
  while (std::getline(lines, line)) {
    std::smatch match;
    if (std::regex_match(line, match, key_line)) {
      keys.insert(match[1]);
      line = line.substr(2);
    }
    uncommented += line + "\n";
  }
  config = core::TrainerConfig::quick();
  ASSERT_EQ(ingest::parse_training_config(uncommented, &config), "");
  EXPECT_EQ(config.to_key_values(), core::TrainerConfig::product_default().to_key_values());
  for (const auto& [key, value] : core::TrainerConfig().to_key_values())
    EXPECT_TRUE(keys.count(key)) << "the template lacks " << key;
  // the reference preset from YAML
  ASSERT_EQ(ingest::parse_training_config("preset: reference\nseed: 4\n", &config), "");
  EXPECT_EQ(config.policy_steps, 500000);
  EXPECT_EQ(config.seed, 4u);
  EXPECT_EQ(ingest::parse_training_config("preset: fast\n", &config),
            "training config: preset: unknown preset 'fast' (default, reference, quick)");
}

}  // namespace
}  // namespace adr_imitation
