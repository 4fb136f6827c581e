// Closed-loop evaluation of trained models in-process (same environment code as sim_node, no
// ROS): per model the mean return and normalised score over seeded deterministic episodes, and
// mean +- std across the models (e.g. one per training seed).
//   adr_evaluate --task pendulum [--episodes 10] [--seed 900000] [--csv out.csv] MODEL...
// Exit codes: 0 success, 2 bad arguments or an unloadable model/task.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/statistics.h"
#include "adr_imitation/eval/experiment.h"
#include "adr_imitation/sim/builtin_tasks.h"

using namespace adr_imitation;

int main(int argc, char** argv) {
  std::string task = "pendulum", csv;
  int episodes = 10;
  unsigned long seed = 900000;
  std::vector<std::string> models;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--task" && i + 1 < argc) {
      task = argv[++i];
    } else if (arg == "--episodes" && i + 1 < argc) {
      episodes = std::atoi(argv[++i]);
    } else if (arg == "--seed" && i + 1 < argc) {
      seed = std::stoul(argv[++i]);
    } else if (arg == "--csv" && i + 1 < argc) {
      csv = argv[++i];
    } else if (arg == "--help" || arg == "-h") {
      std::printf(
          "usage: adr_evaluate --task NAME|TASK.yaml [--episodes N] [--seed S] "
          "[--csv FILE] MODEL...\n");
      return 0;
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(stderr, "adr_evaluate: unknown option '%s' (see --help)\n", arg.c_str());
      return 2;
    } else {
      models.push_back(arg);
    }
  }
  if (models.empty() || episodes < 1) {
    std::fprintf(stderr, "adr_evaluate: give at least one model file and --episodes >= 1\n");
    return 2;
  }
  const std::string task_path =
      task.find('/') == std::string::npos && task.find(".yaml") == std::string::npos
          ? sim::builtin_task_path(task)
          : task;
  auto loaded = sim::Environment::load(task_path);
  if (!loaded.ok()) {
    std::fprintf(stderr, "adr_evaluate: %s\n", loaded.error.c_str());
    return 2;
  }
  sim::Environment& env = *loaded.env;
  std::vector<double> scores;
  for (std::size_t m = 0; m < models.size(); ++m) {
    core::Model model;
    const core::FileStatus status = core::load_model(models[m], &model);
    if (!status.ok) {
      std::fprintf(stderr, "adr_evaluate: %s\n", status.message.c_str());
      return 2;
    }
    const std::string mismatch = model.check_dimensions(env.observation_dim(), env.action_dim());
    if (!mismatch.empty()) {
      std::fprintf(stderr, "adr_evaluate: %s: %s for task %s\n", models[m].c_str(),
                   mismatch.c_str(), task.c_str());
      return 2;
    }
    const sim::EvaluationSummary summary = eval::evaluate_model(env, model, episodes, seed);
    std::printf("%-40s return %9.2f +- %-8.2f score %7.1f +- %.1f\n", models[m].c_str(),
                summary.mean_return, summary.std_return, summary.mean_score, summary.std_score);
    scores.push_back(summary.mean_score);
    if (!csv.empty()) {
      std::string error;
      const std::string path = models.size() == 1 ? csv : csv + "." + std::to_string(m);
      if (!eval::write_episodes_csv(path, models[m], env.task_name(), summary, error)) {
        std::fprintf(stderr, "adr_evaluate: %s\n", error.c_str());
        return 2;
      }
    }
  }
  const core::MeanStd summary = core::mean_and_std(scores);
  std::printf("%s: normalised score %.1f +- %.1f over %zu model(s), %d episodes each\n",
              task.c_str(), summary.mean, summary.std, scores.size(), episodes);
  return 0;
}
