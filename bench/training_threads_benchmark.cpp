// Training with 1 and 2 threads, side by side, on a quiet machine and under a competing
// CPU-bound load on every core (prints figures; not a test). Each round trains the same ADR
// model (default network sizes, the default schedule scaled down with its VAE and policy steps
// in proportion) once with 1 thread and once with 2,
// alternating, and reports the median wall time of each and their ratio. The load is
// `stress-ng --cpu <cores>` (Debian's stress-ng; scripts/install_deps.sh --bench installs it).
// Targets: 2 threads >= 1.6x one thread quiet, and never slower than one thread under load.
//   training_threads_benchmark [--rounds N] [--steps N] [--hidden H] [--no-load]
// (--hidden: the width of both VAEs' hidden layers; default: the trainer's default)
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/core/thread_pool.h"
#include "adr_imitation/core/trainer.h"
#include "process_group.h"

namespace {

using namespace adr_imitation;

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

double train_seconds(const core::Dataset& data, core::TrainerConfig config, int threads) {
  config.threads = threads;
  const auto start = std::chrono::steady_clock::now();
  const core::TrainingResult result = core::train(data, config);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!result.ok()) {
    std::printf("training failed: %s\n", result.message.c_str());
    std::exit(1);
  }
  return seconds;
}

void run_phase(const char* label, const core::Dataset& data, const core::TrainerConfig& config,
               int rounds, bool loaded) {
  std::vector<double> one, two;
  for (int r = 0; r < rounds; ++r) {
    one.push_back(train_seconds(data, config, 1));
    two.push_back(train_seconds(data, config, 2));
  }
  const double t1 = median(one), t2 = median(two), speedup = t1 / t2;
  std::printf("%-22s 1 thread %7.2f s   2 threads %7.2f s   speedup %.2fx  ", label, t1, t2,
              speedup);
  if (!loaded)
    std::printf("(target >= 1.6: %s)\n", speedup >= 1.6 ? "met" : "MISSED");
  else
    std::printf("(target >= 1.0: %s)\n", speedup >= 1.0 ? "met" : "MISSED");
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 3, steps = 1200, hidden = 0;  // 1200: a tenth of the default schedule
  bool with_load = true;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--rounds") == 0 && i + 1 < argc) {
      rounds = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--steps") == 0 && i + 1 < argc) {
      steps = std::max(10, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--hidden") == 0 && i + 1 < argc) {
      hidden = std::max(8, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--no-load") == 0) {
      with_load = false;
    } else {
      std::printf(
          "usage: training_threads_benchmark [--rounds N (3)] [--steps N (1200)] [--hidden H] "
          "[--no-load]\n");
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
  }
  core::SyntheticProblemConfig problem_config;
  problem_config.state_dim = 11;
  problem_config.action_dim = 3;
  problem_config.suboptimal_episodes = 60;
  const core::SyntheticProblem problem = core::make_synthetic_problem(problem_config);
  core::TrainerConfig config;  // the default: adr_no_ade, network sizes and batch sizes
  // the default schedule scaled down: VAE and policy steps in the defaults' proportion
  const core::TrainerConfig defaults;
  config.vae_steps = steps;
  config.policy_steps =
      std::max<std::int64_t>(10, steps * defaults.policy_steps / defaults.vae_steps);
  if (hidden > 0)
    config.vae_hidden = {hidden, hidden};
  std::printf(
      "ADR (%s), VAEs %d-%d, policy %d-%d, %d VAE + %d policy steps, %zu samples; %d "
      "cores available; median of %d rounds\n",
      core::algorithm_name(config.algorithm), config.vae_hidden[0], config.vae_hidden[1],
      config.policy_hidden[0], config.policy_hidden[1], steps,
      static_cast<int>(config.policy_steps), static_cast<std::size_t>(problem.dataset.size()),
      core::available_cores(), rounds);
  run_phase("quiet machine", problem.dataset, config, rounds, false);
  if (!with_load)
    return 0;
  const std::string cores = std::to_string(std::thread::hardware_concurrency());
  const pid_t stress = bench::spawn({"/usr/bin/stress-ng", "--cpu", cores, "--quiet"});
  std::this_thread::sleep_for(std::chrono::seconds(1));
  if (stress <= 0 || waitpid(stress, nullptr, WNOHANG) != 0) {
    std::printf("stress-ng did not start (scripts/install_deps.sh --bench installs it)\n");
    return 1;
  }
  run_phase(("stress-ng --cpu " + cores).c_str(), problem.dataset, config, rounds, true);
  bench::stop_group(stress);
  return 0;
}
