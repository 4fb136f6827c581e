// The CI guards of the product's default algorithm, trained the way TrainerConfig's defaults
// say (only the network sizes and step counts scaled down to CI size), in closed loop:
// - clean demonstrations: it must beat behaviour cloning on all the data by a margin, on a cell
//   where the weighting decides (the pendulum, 5 demonstrations, a replay-like auxiliary set);
// - imperfect demonstrations: it must beat cloning the demonstrations by a margin where their
//   mistakes are what cloning copies (the cartpole, one imperfect demonstration, replay-like
//   auxiliary data). The weighting of before 2026-12-18, whose ratio piled the demonstrations'
//   weight on those mistakes, misses it.
// Each guard run with the weights made uniform (an infinite temperature: every weight 1, i.e.
// BC on all the data) must fail, so the guards check the weighting and not only that training
// works.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "adr_imitation/core/trainer.h"
#include "adr_imitation/eval/experiment.h"
#include "adr_imitation/sim/builtin_tasks.h"

namespace adr_imitation::eval {
namespace {

constexpr int kSeeds = 3;
constexpr int kDemonstrations = 5;
constexpr int kAuxiliaryEpisodes = 20;
constexpr int kEvaluationEpisodes = 10;
// the guard: the default's mean over the seeds at least kFloor, and kMargin above BC-all's
constexpr double kFloor = 55.0;
constexpr double kMargin = 15.0;
// the imperfect guard: kImperfectMargin above BC-demo's mean. At CI size (2026-12-18) the
// default scored 75.3, BC-demo 68.0, the ratio on the demonstrations 59.0 and uniform weights
// 42.1 (3 seeds; the runs are deterministic, so the margins are not noise)
constexpr double kImperfectMargin = 3.0;

// A guard's cell: task, regime and demonstration count.
struct Cell {
  const char* task;
  const char* regime;
  int demonstrations;
};
constexpr Cell kCleanCell = {"pendulum", "replay", kDemonstrations};
constexpr Cell kImperfectCell = {"cartpole", "imperfect_replay", 1};

// The product's defaults at CI size: everything but the network sizes and step counts as
// shipped (algorithm, weight mode, trust region, temperature, VAE beta, sampling, schedule).
core::TrainerConfig ci_sized(core::TrainerConfig config) {
  config.vae_hidden = {128, 128};
  config.vae_steps = 3000;
  config.policy_hidden = {128, 128};
  config.policy_steps = 3000;
  return config;
}

// Mean normalised closed-loop score over the seeds (data seed s + 1, training seed s,
// evaluation seeds 900000 + 100 s: the benchmark's scheme).
double mean_score(const core::TrainerConfig& config, const char* label,
                  const Cell& cell = kCleanCell) {
  auto loaded = sim::Environment::load(sim::builtin_task_path(cell.task));
  EXPECT_TRUE(loaded.ok()) << loaded.error;
  if (!loaded.ok())
    return 0.0;
  sim::Environment& env = *loaded.env;
  double total = 0.0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    core::Dataset dataset;
    std::string error;
    EXPECT_TRUE(make_task_dataset(env, cell.regime, cell.demonstrations, kAuxiliaryEpisodes,
                                  seed + 1, dataset, error))
        << error;
    core::TrainerConfig seeded = config;
    seeded.seed = static_cast<std::uint64_t>(seed);
    const core::TrainingResult result = core::train(dataset, seeded);
    EXPECT_TRUE(result.ok()) << result.message;
    if (!result.ok())
      return 0.0;
    const sim::EvaluationSummary summary =
        evaluate_model(env, result.model, kEvaluationEpisodes, 900000 + 100 * seed);
    std::printf("  %-28s %s %s LfD(%d) seed %d: %6.1f\n", label, cell.task, cell.regime,
                cell.demonstrations, seed, summary.mean_score);
    total += summary.mean_score;
  }
  return total / kSeeds;
}

struct GuardScores {
  double candidate = 0.0, bc_all = 0.0;
  bool passes() const { return candidate >= kFloor && candidate >= bc_all + kMargin; }
};

// BC-all is trained once and shared by both tests of the binary.
double bc_all_score() {
  static const double score = [] {
    core::TrainerConfig config = ci_sized(core::TrainerConfig::product_default());
    config.algorithm = core::Algorithm::kBcAll;
    return mean_score(config, "bc_all");
  }();
  return score;
}

TEST(DefaultAlgorithm, BeatsBehaviourCloningOnAllDataInClosedLoop) {
  const core::TrainerConfig config = ci_sized(core::TrainerConfig::product_default());
  const std::string label = std::string("default (") + core::algorithm_name(config.algorithm) +
                            ", " + core::weight_mode_name(config.weight_mode) + ")";
  GuardScores scores;
  scores.candidate = mean_score(config, label.c_str());
  scores.bc_all = bc_all_score();
  std::printf("  default %.1f, bc_all %.1f (guard: >= %.0f and >= bc_all + %.0f)\n",
              scores.candidate, scores.bc_all, kFloor, kMargin);
  EXPECT_GE(scores.candidate, kFloor);
  EXPECT_GE(scores.candidate, scores.bc_all + kMargin);
}

TEST(DefaultAlgorithm, TheGuardFailsWhenTheWeightsAreUniform) {
  core::TrainerConfig config = ci_sized(core::TrainerConfig::product_default());
  if (!core::uses_density_models(config.algorithm) || !core::is_stable(config.weight_mode))
    GTEST_FAIL() << "the default is no longer a stable density weighting; make this test break "
                    "its weighting another way";
  // exp(d / T) with T = 1e12 is 1 for every sample: the weighting is switched off
  config.weight_temperature = 1e12;
  GuardScores scores;
  scores.candidate = mean_score(config, "default, uniform weights");
  scores.bc_all = bc_all_score();
  std::printf("  uniform weights %.1f, bc_all %.1f\n", scores.candidate, scores.bc_all);
  EXPECT_FALSE(scores.passes());
}

// BC on the imperfect cell's demonstrations, trained once and shared by its tests.
double bc_demo_score() {
  static const double score = [] {
    core::TrainerConfig config = ci_sized(core::TrainerConfig::product_default());
    config.algorithm = core::Algorithm::kBcDemo;
    return mean_score(config, "bc_demo", kImperfectCell);
  }();
  return score;
}

TEST(DefaultAlgorithm, BeatsCloningImperfectDemonstrationsInClosedLoop) {
  const core::TrainerConfig config = ci_sized(core::TrainerConfig::product_default());
  const double score = mean_score(config, "default", kImperfectCell);
  std::printf("  default %.1f, bc_demo %.1f (guard: >= bc_demo + %.0f)\n", score, bc_demo_score(),
              kImperfectMargin);
  EXPECT_GE(score, bc_demo_score() + kImperfectMargin);
}

TEST(DefaultAlgorithm, TheImperfectGuardFailsForTheOldWeightingAndForUniformWeights) {
  core::TrainerConfig config = ci_sized(core::TrainerConfig::product_default());
  if (!core::uses_density_models(config.algorithm) || !core::is_stable(config.weight_mode))
    GTEST_FAIL() << "the default is no longer a stable density weighting; make this test break "
                    "its weighting another way";
  // the weighting of before: every demonstration sample weighted by its own ratio
  config.weight_demonstration_median = false;
  const double old_weighting = mean_score(config, "ratio on the demonstrations", kImperfectCell);
  config.weight_demonstration_median = true;
  config.weight_temperature = 1e12;  // every weight 1
  const double uniform = mean_score(config, "uniform weights", kImperfectCell);
  std::printf("  ratio on the demonstrations %.1f, uniform weights %.1f, bc_demo %.1f\n",
              old_weighting, uniform, bc_demo_score());
  EXPECT_LT(old_weighting, bc_demo_score() + kImperfectMargin);
  EXPECT_LT(uniform, bc_demo_score() + kImperfectMargin);
}

}  // namespace
}  // namespace adr_imitation::eval
