// The parameter checks of the simulator, trainer, evaluator and pipeline nodes (the policy
// server's are in test/serve/serve_field_rostest.cpp), all by ros_params::ParameterReader: each
// case starts its node itself (no node in the .test) with
//   - a misspelt parameter: the node logs it once (WARN) by name with the nearest known one,
//     exactly as the server words it, and starts all the same;
//   - a value of the wrong type or out of range: the node stops (exit code 1) with the message
//     naming the parameter.
// One .test per node selects its cases with --gtest_filter: test/sim/sim_params.test,
// test/trainer/trainer_params.test, test/eval/evaluator_params.test,
// test/pipeline/pipeline_params.test.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "node_process.h"
#include "wait_for.h"

namespace adr_imitation {
namespace {

using test_support::log_messages;
using test_support::NodeProcess;
using test_support::wait_for;

std::string temp_dir() {
  static const std::string dir = [] {
    char pattern[] = "/tmp/node_params_rostest_XXXXXX";
    return std::string(mkdtemp(pattern));
  }();
  return dir;
}

std::string joined(const std::vector<std::string>& args) {
  std::string text;
  for (const auto& arg : args)
    text += (text.empty() ? "" : " ") + arg;
  return text;
}

// "__name:=sim_type_1" -> "sim_type_1": each process under a name of its own (a private
// parameter stays on the master after its node ends)
std::string node_name(const std::vector<std::string>& args) {
  const std::string prefix = "__name:=";
  return args.at(0).compare(0, prefix.size(), prefix) == 0 ? args[0].substr(prefix.size()) : "node";
}

struct BadStart {
  std::vector<std::string> args;  // the first one "__name:=..."
  std::string message;            // the whole log message, "adr sim: ~x must be ..."
};

// The node stops with exit code 1 and logs `bad.message`, exactly, once.
void expect_refused(const std::string& binary, const BadStart& bad) {
  SCOPED_TRACE(joined(bad.args));
  NodeProcess node(binary, bad.args, temp_dir() + "/" + node_name(bad.args) + ".log");
  const int code = node.wait_exit(60.0);
  const std::string output = node.output();
  EXPECT_EQ(code, 1) << output;
  const std::vector<std::string> lines = log_messages(output, bad.message);
  ASSERT_EQ(lines.size(), 1u) << "expected '" << bad.message << "' once in:\n" << output;
  EXPECT_EQ(lines[0], bad.message) << output;
}

// The node starts (its `ready` line, when it has one), logs exactly `warnings` as its
// "unknown parameter" lines and is still up a second later.
void expect_reported(const std::string& binary, const std::vector<std::string>& args,
                     const std::string& ready, const std::vector<std::string>& warnings) {
  SCOPED_TRACE(joined(args));
  NodeProcess node(binary, args, temp_dir() + "/" + node_name(args) + ".log");
  const bool up = wait_for(
      [&] {
        if (!node.running())
          return true;
        const std::string output = node.output();
        if (!ready.empty() && output.find(ready) == std::string::npos)
          return false;
        return log_messages(output, "unknown parameter").size() >= warnings.size();
      },
      60.0, 0.05);
  EXPECT_TRUE(up) << node.output();
  EXPECT_EQ(node.wait_exit(1.0), -1) << "the node stopped:\n" << node.output();
  node.stop();
  const std::string output = node.output();
  if (!ready.empty()) {
    EXPECT_NE(output.find(ready), std::string::npos) << output;
  }
  EXPECT_EQ(log_messages(output, "unknown parameter"), warnings) << output;
}

// --- the simulator ---

TEST(SimParams, MisspeltParametersAreReportedByName) {
  expect_reported(
      SIM_NODE_BIN,
      {"__name:=sim_misspelt", "_lockstep_timout:=0.3", "_colour:=red", "_start_paused:=true",
       "_tf_every:=0", "_markers_every:=0",
       // what launch/include/runtime_node.launch sets for every node
       "_inline_callbacks:=true"},
      "adr sim: task 'pendulum'",
      {"adr sim: unknown parameter ~colour (ignored)",
       "adr sim: unknown parameter ~lockstep_timout (did you mean ~lockstep_timeout?)"});
}

TEST(SimParams, WrongTypesAndRangesStopTheNodeNamingTheParameter) {
  const std::vector<BadStart> bad = {
      {{"__name:=sim_type_1", "_lockstep_timeout:=fast"},
       "adr sim: ~lockstep_timeout must be a number, got a string ('fast')"},
      {{"__name:=sim_type_2", "_seed:=1.5"},
       "adr sim: ~seed must be an integer, got a number (1.5)"},
      {{"__name:=sim_type_3", "_auto_reset:=3"},
       "adr sim: ~auto_reset must be true or false, got an integer (3)"},
      {{"__name:=sim_type_4", "_task:=7"}, "adr sim: ~task must be a string, got an integer (7)"},
      {{"__name:=sim_range_1", "_lockstep_timeout:=0"},
       "adr sim: ~lockstep_timeout must be > 0 s, got 0"},
      {{"__name:=sim_range_2", "_max_episodes:=-2"},
       "adr sim: ~max_episodes must be >= 0 (0 = no limit), got -2"},
      {{"__name:=sim_range_3", "_mode:=sometimes"},
       "adr sim: ~mode must be 'lockstep' or 'realtime', got 'sometimes'"},
  };
  for (const BadStart& start : bad)
    expect_refused(SIM_NODE_BIN, start);
}

// --- the trainer ---

TEST(TrainerParams, MisspeltParametersAreReportedByName) {
  // the action server's own parameters, under ~train, are not the trainer's mistakes
  ros::param::set("/trainer_misspelt/train/status_list_timeout", 5.0);
  expect_reported(TRAINER_NODE_BIN,
                  {"__name:=trainer_misspelt", "_preset:=quick",
                   "_output_dir:=" + temp_dir() + "/models", "_progres_rate:=5"},
                  "adr trainer: ready",
                  {"adr trainer: unknown parameter ~progres_rate (did you mean ~progress_rate?)"});
}

TEST(TrainerParams, WrongTypesAndRangesStopTheNodeNamingTheParameter) {
  // a list, as a YAML file loaded with <rosparam> gives it (the command line cannot)
  XmlRpc::XmlRpcValue bags;
  bags[0] = std::string("demo.bag");
  bags[1] = 1;
  ros::param::set("/trainer_type_3/demonstration_bags", bags);
  const std::vector<BadStart> bad = {
      {{"__name:=trainer_type_1", "_progress_rate:=fast"},
       "adr trainer: ~progress_rate must be a number, got a string ('fast')"},
      {{"__name:=trainer_type_2", "_config_overrides:=3"},
       "adr trainer: ~config_overrides must be a string or a list of strings, got an integer (3)"},
      {{"__name:=trainer_type_3"},
       "adr trainer: ~demonstration_bags[1] must be a string, got an integer (1)"},
      {{"__name:=trainer_type_4", "_preset:=true"},
       "adr trainer: ~preset must be a string, got a boolean (true)"},
      {{"__name:=trainer_range_1", "_progress_rate:=0"},
       "adr trainer: ~progress_rate must be > 0 Hz, got 0"},
  };
  for (const BadStart& start : bad)
    expect_refused(TRAINER_NODE_BIN, start);
}

// --- the evaluator ---

TEST(EvaluatorParams, MisspeltParametersAreReportedByName) {
  // no ready line: it waits for episode results (~timeout 120 s)
  expect_reported(EVALUATOR_NODE_BIN,
                  {"__name:=evaluator_misspelt", "_episdoes:=3", "_inline_callbacks:=false"}, "",
                  {"adr evaluator: unknown parameter ~episdoes (did you mean ~episodes?)"});
}

TEST(EvaluatorParams, WrongTypesAndRangesStopTheNodeNamingTheParameter) {
  const std::vector<BadStart> bad = {
      {{"__name:=evaluator_type_1", "_episodes:=many"},
       "adr evaluator: ~episodes must be an integer, got a string ('many')"},
      {{"__name:=evaluator_type_2", "_timeout:=soon"},
       "adr evaluator: ~timeout must be a number, got a string ('soon')"},
      {{"__name:=evaluator_type_3", "_end_launch:=1"},
       "adr evaluator: ~end_launch must be true or false, got an integer (1)"},
      {{"__name:=evaluator_range_1", "_episodes:=0"},
       "adr evaluator: ~episodes must be >= 1, got 0"},
      {{"__name:=evaluator_range_2", "_timeout:=-5"},
       "adr evaluator: ~timeout must be > 0 s, got -5"},
  };
  for (const BadStart& start : bad)
    expect_refused(EVALUATOR_NODE_BIN, start);
}

// --- the pipeline ---

TEST(PipelineParams, MisspeltParametersAreReportedByName) {
  // it collects its two bags, then waits for a trainer that never comes: stopped before
  expect_reported(
      PIPELINE_NODE_BIN,
      {"__name:=pipeline_misspelt", "_output_dir:=" + temp_dir() + "/pipeline", "_demo_episodes:=1",
       "_suboptimal_episodes:=1", "_trainer_service:=/nobody/retrain", "_timout:=5"},
      "adr pipeline: 1/4 collected",
      {"adr pipeline: unknown parameter ~timout (did you mean ~timeout?)"});
}

TEST(PipelineParams, WrongTypesAndRangesStopTheNodeNamingTheParameter) {
  const std::vector<BadStart> bad = {
      {{"__name:=pipeline_type_1", "_demo_episodes:=many"},
       "adr pipeline: ~demo_episodes must be an integer, got a string ('many')"},
      {{"__name:=pipeline_type_2", "_config_overrides:=7"},
       "adr pipeline: ~config_overrides must be a string or a list of strings, got an integer "
       "(7)"},
      {{"__name:=pipeline_type_3", "_timeout:=later"},
       "adr pipeline: ~timeout must be a number, got a string ('later')"},
      {{"__name:=pipeline_range_1", "_timeout:=0"}, "adr pipeline: ~timeout must be > 0 s, got 0"},
      {{"__name:=pipeline_range_2", "_demo_episodes:=0"},
       "adr pipeline: ~demo_episodes must be >= 1, got 0"},
  };
  for (const BadStart& start : bad)
    expect_refused(PIPELINE_NODE_BIN, start);
}

}  // namespace
}  // namespace adr_imitation

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_params_rostest");
  ros::NodeHandle node;
  return RUN_ALL_TESTS();
}
