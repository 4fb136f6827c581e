// Measures the reference returns of a task (scripted expert and uniform random, mean over many
// seeded episodes) and the score of every behaviour, to be stored in the task YAML:
//   sim_reference_returns <task name or yaml> [episodes=50] [first_seed=1000]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "adr_imitation/sim/behaviour.h"
#include "adr_imitation/sim/builtin_tasks.h"
#include "adr_imitation/sim/rollout.h"

using namespace adr_imitation::sim;

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0) {
    std::fprintf(argc < 2 ? stderr : stdout,
                 "usage: %s <task name or yaml> [episodes=50] [first_seed=1000]\n"
                 "The scripted expert's and the random behaviour's returns on a task (the\n"
                 "reference returns of the normalised score).\n",
                 argv[0]);
    return argc < 2 ? 2 : 0;
  }
  const int episodes = argc > 2 ? std::atoi(argv[2]) : 50;
  const std::uint64_t first_seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1000;
  auto loaded = Environment::load(builtin_task_path(argv[1]));
  if (!loaded.ok()) {
    std::fprintf(stderr, "%s\n", loaded.error.c_str());
    return 1;
  }
  Environment& env = *loaded.env;
  double expert_mean = 0, random_mean = 0;
  for (const auto& name : behaviour_names()) {
    std::string error;
    auto behaviour = make_behaviour(name, env, error);
    if (!behaviour) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 1;
    }
    const auto summary = evaluate(env, *behaviour, episodes, first_seed);
    if (std::getenv("VERBOSE"))
      std::printf("%s", format_summary(summary, argv[1], name).c_str());
    if (name == "expert")
      expert_mean = summary.mean_return;
    if (name == "random")
      random_mean = summary.mean_return;
    std::printf("%-13s return %10.4f +- %8.4f  score %8.2f +- %7.2f\n", name.c_str(),
                summary.mean_return, summary.std_return, summary.mean_score, summary.std_score);
  }
  std::printf("reference_returns: {expert: %.4f, random: %.4f}\n", expert_mean, random_mean);
  return 0;
}
