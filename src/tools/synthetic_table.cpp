// Trains ADR (every weight mode), ADR without ADE and the BC baselines on the learning core's
// synthetic problem for several seeds and prints a table of expert-action errors.
//   adr_synthetic_table [--seeds N] [--preset default|quick|reference] [key=value ...]
// (weight_support_scale defaults to 0 here, see below)
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/core/statistics.h"
#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/core/trainer.h"

using namespace adr_imitation::core;

int main(int argc, char** argv) {
  int seeds = 3;
  TrainerConfig base;
  KeyValues overrides;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (arg == "--preset" && i + 1 < argc) {
      if (!TrainerConfig::from_preset(argv[++i], &base)) {
        std::fprintf(stderr, "unknown preset '%s' (default, quick, reference)\n", argv[i]);
        return 2;
      }
    } else if (arg.find('=') != std::string::npos) {
      overrides.emplace_back(arg.substr(0, arg.find('=')), arg.substr(arg.find('=') + 1));
    } else {
      const bool help = arg == "--help";
      std::fprintf(help ? stdout : stderr,
                   "usage: adr_synthetic_table [--seeds N] [--preset NAME] [key=value ...]\n");
      return help ? 0 : 2;
    }
  }
  // the synthetic problem's demonstrations are sparse in 8-D and P* extrapolates well: the
  // state-space trust region of the weights is off unless asked for (weight_support_scale=...)
  base.weight_support_scale = 0.0;
  const std::string error = base.apply(overrides);
  if (!error.empty()) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }

  struct Variant {
    const char* label;
    Algorithm algorithm;
    WeightMode mode;
    double adversarial_weight = -1.0;  // < 0: the config's value
  };
  const std::vector<Variant> variants = {
      {"ADR stable_clipped", Algorithm::kAdr, WeightMode::kStableClipped},
      {"ADR stable_exponential", Algorithm::kAdr, WeightMode::kStableExponential},
      {"ADR reference_batch_mean", Algorithm::kAdr, WeightMode::kReferenceBatchMean},
      {"ADR reference_per_sample", Algorithm::kAdr, WeightMode::kReferencePerSample},
      {"ADR stable_clipped, ADE 1", Algorithm::kAdr, WeightMode::kStableClipped, 1.0},
      {"ADR-noADE stable_clipped", Algorithm::kAdrNoAde, WeightMode::kStableClipped},
      {"BC demo", Algorithm::kBcDemo, WeightMode::kStableClipped},
      {"BC all", Algorithm::kBcAll, WeightMode::kStableClipped},
      {"BC top", Algorithm::kBcTop, WeightMode::kStableClipped},
  };
  std::printf(
      "synthetic problem: expert-action MSE on held-out states (lower is better), "
      "mean +- std over %d seeds\n\n",
      seeds);
  std::printf("| %-26s | %-19s | %-10s | %-8s |\n", "algorithm", "expert-action MSE", "weight AUC",
              "time s");
  std::printf("|%s|%s|%s|%s|\n", std::string(28, '-').c_str(), std::string(21, '-').c_str(),
              std::string(12, '-').c_str(), std::string(10, '-').c_str());
  for (const Variant& variant : variants) {
    std::vector<double> errors;
    double auc = 0.0, seconds = 0.0;
    for (int seed = 0; seed < seeds; ++seed) {
      SyntheticProblemConfig problem_config;
      problem_config.seed = 100 + seed;
      const SyntheticProblem problem = make_synthetic_problem(problem_config);
      TrainerConfig config = base;
      config.algorithm = variant.algorithm;
      config.weight_mode = variant.mode;
      if (variant.adversarial_weight >= 0.0)
        config.adversarial_weight = variant.adversarial_weight;
      config.seed = seed;
      const TrainingResult result = train(problem.dataset, config);
      if (!result.ok()) {
        std::fprintf(stderr, "%s seed %d: %s\n", variant.label, seed, result.message.c_str());
        errors.push_back(std::nan(""));
        continue;
      }
      const PolicyRuntime runtime(result.model);
      errors.push_back(
          expert_action_error(problem, [&](const double* s, double* a) { runtime.act(s, a); }));
      auc += result.weights.separation_auc / seeds;
      for (const auto& phase : result.phases)
        seconds += phase.seconds / seeds;
    }
    const MeanStd summary = mean_and_std(errors);
    char auc_text[32] = "-";
    if (uses_density_models(variant.algorithm))
      std::snprintf(auc_text, sizeof(auc_text), "%.3f", auc);
    std::printf("| %-26s | %8.4f +- %-7.4f | %-10s | %8.1f |\n", variant.label, summary.mean,
                summary.std, auc_text, seconds);
    std::fflush(stdout);
  }
  return 0;
}
