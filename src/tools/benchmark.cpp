// The in-process benchmark table: for every task, data regime and demonstration count, trains
// every algorithm for several seeds and evaluates the final policy in closed loop (same
// environment code as the simulator node, no ROS). Writes results.csv (one row per training),
// results.md (the table) and metrics.csv (every training's loss history, long format).
//   adr_benchmark [--tasks pendulum,cartpole,reacher] [--regimes medium,replay,...]
//                 [--demos 1,5] [--seeds 3] [--suboptimal-episodes 40] [--eval-episodes 10]
//                 [--algorithms adr:stable_clipped,...] [--preset default] [--set key=value]...
//                 [--save-first-model PATH] [--output DIR]
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/statistics.h"
#include "adr_imitation/core/trainer.h"
#include "adr_imitation/eval/experiment.h"
#include "adr_imitation/sim/builtin_tasks.h"

using namespace adr_imitation;

namespace {

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (!item.empty())
      items.push_back(item);
  }
  return items;
}

// "algorithm[:weight_mode]" -> config
bool apply_variant(const std::string& variant, core::TrainerConfig& config, std::string& error) {
  const std::size_t colon = variant.find(':');
  const std::string algorithm = variant.substr(0, colon);
  if (!core::parse_algorithm(algorithm, &config.algorithm)) {
    error = "unknown algorithm '" + algorithm + "'";
    return false;
  }
  if (colon != std::string::npos &&
      !core::parse_weight_mode(variant.substr(colon + 1), &config.weight_mode)) {
    error = "unknown weight mode '" + variant.substr(colon + 1) + "'";
    return false;
  }
  return true;
}

const char* const kUsage =
    "usage: adr_benchmark [options]\n"
    "Trains every algorithm on every task x data regime x demonstration count for several\n"
    "seeds, evaluates each final policy in closed loop in-process, and writes results.csv,\n"
    "results.md and metrics.csv into the output directory.\n"
    "  --tasks A,B               built-in tasks (default pendulum,cartpole,reacher)\n"
    "  --regimes A,B             medium, replay, medium_expert and the same with imperfect\n"
    "                            demonstrations: imperfect_medium, imperfect_replay,\n"
    "                            imperfect_medium_expert (default all six)\n"
    "  --demos 1,5               demonstration episodes per cell (default 1,5)\n"
    "  --seeds N                 training seeds per cell (default 3)\n"
    "  --suboptimal-episodes N   auxiliary episodes (default 40)\n"
    "  --eval-episodes N         closed-loop evaluation episodes per seed (default 10)\n"
    "  --algorithms A,B          algorithm[:weight_mode] list, e.g. adr_no_ade:stable_exponential\n"
    "                            (default: ADR with ADE in every weight mode, ADR without ADE\n"
    "                            in both stable modes, bc_demo, bc_all, bc_top, dwbc)\n"
    "  --preset NAME             default, quick or reference (default: default)\n"
    "  --set key=value           any training parameter (repeatable)\n"
    "  --save-first-model PATH   write the model of the first successful training (first task,\n"
    "                            regime, demos and algorithm, seed 0) to PATH and its in-process\n"
    "                            evaluation (task, episodes, first seed, score) to PATH.txt,\n"
    "                            for a check of the same model through the ROS loop\n"
    "  --output DIR              (default benchmark_results)\n"
    "exit codes: 0 done, 2 bad arguments\n";

struct Cell {
  std::vector<double> seed_scores;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> tasks = {"pendulum", "cartpole", "reacher"};
  std::vector<std::string> regimes = eval::regime_names();
  std::vector<std::string> demos = {"1", "5"};
  std::vector<std::string> algorithms = {"adr:stable_clipped",
                                         "adr:stable_exponential",
                                         "adr:reference_batch_mean",
                                         "adr:reference_per_sample",
                                         "adr_no_ade:stable_exponential",
                                         "adr_no_ade:stable_clipped",
                                         "bc_demo",
                                         "bc_all",
                                         "bc_top",
                                         "dwbc"};
  int seeds = 3, suboptimal_episodes = 40, eval_episodes = 10;
  std::string output = "benchmark_results";
  std::string first_model_path;
  core::TrainerConfig base;
  core::KeyValues overrides;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    const bool has_value = i + 1 < argc;
    if (flag == "--help" || flag == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (flag == "--tasks" && has_value)
      tasks = split(argv[++i]);
    else if (flag == "--regimes" && has_value)
      regimes = split(argv[++i]);
    else if (flag == "--demos" && has_value)
      demos = split(argv[++i]);
    else if (flag == "--algorithms" && has_value)
      algorithms = split(argv[++i]);
    else if (flag == "--seeds" && has_value)
      seeds = std::atoi(argv[++i]);
    else if (flag == "--suboptimal-episodes" && has_value)
      suboptimal_episodes = std::atoi(argv[++i]);
    else if (flag == "--eval-episodes" && has_value)
      eval_episodes = std::atoi(argv[++i]);
    else if (flag == "--output" && has_value)
      output = argv[++i];
    else if (flag == "--save-first-model" && has_value)
      first_model_path = argv[++i];
    else if (flag == "--preset" && has_value) {
      if (!core::TrainerConfig::from_preset(argv[++i], &base)) {
        std::fprintf(stderr, "unknown preset '%s' (default, quick, reference)\n", argv[i]);
        return 2;
      }
    } else if (flag == "--set" && has_value) {
      const std::string kv = argv[++i];
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos) {
        std::fprintf(stderr, "--set needs key=value, got '%s'\n", kv.c_str());
        return 2;
      }
      overrides.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    } else {
      std::fprintf(stderr, "unknown or incomplete argument '%s' (see adr_benchmark --help)\n",
                   flag.c_str());
      return 2;
    }
  }
  const std::string config_error = base.apply(overrides);
  if (!config_error.empty()) {
    std::fprintf(stderr, "%s\n", config_error.c_str());
    return 2;
  }
  ::mkdir(output.c_str(), 0755);
  std::ofstream csv(output + "/results.csv");
  csv << "task,regime,demos,algorithm,seed,mean_return,normalized_score,weight_auc,train_seconds\n";
  // the loss history of every training (long format), the source of the learning curves
  std::ofstream metrics(output + "/metrics.csv");
  metrics << "task,regime,demos,algorithm,seed,phase,step,metric,value\n";
  metrics.precision(7);

  // (task, regime, demos, algorithm) -> per-seed scores
  std::map<std::vector<std::string>, Cell> cells;
  bool first_model_saved = false;
  for (const std::string& task : tasks) {
    auto loaded = sim::Environment::load(sim::builtin_task_path(task));
    if (!loaded.ok()) {
      std::fprintf(stderr, "%s\n", loaded.error.c_str());
      return 2;
    }
    sim::Environment& env = *loaded.env;
    for (const std::string& regime : regimes) {
      for (const std::string& demo_text : demos) {
        const int demo_episodes = std::atoi(demo_text.c_str());
        for (int seed = 0; seed < seeds; ++seed) {
          core::Dataset dataset;
          std::string error;
          if (!eval::make_task_dataset(env, regime, demo_episodes, suboptimal_episodes, seed + 1,
                                       dataset, error)) {
            std::fprintf(stderr, "%s\n", error.c_str());
            return 2;
          }
          for (const std::string& algorithm : algorithms) {
            core::TrainerConfig config = base;
            if (!apply_variant(algorithm, config, error)) {
              std::fprintf(stderr, "%s\n", error.c_str());
              return 2;
            }
            config.seed = static_cast<std::uint64_t>(seed);
            const core::TrainingResult result = core::train(dataset, config);
            double seconds = 0.0;
            for (const auto& phase : result.phases)
              seconds += phase.seconds;
            double score = std::nan(""), mean_return = std::nan("");
            if (result.ok()) {
              const std::uint64_t first_eval_seed = 900000 + 100 * seed;
              const sim::EvaluationSummary summary =
                  eval::evaluate_model(env, result.model, eval_episodes, first_eval_seed);
              score = summary.mean_score;
              mean_return = summary.mean_return;
              if (!first_model_path.empty() && !first_model_saved) {
                const core::FileStatus saved = core::save_model(first_model_path, result.model);
                if (!saved.ok) {
                  std::fprintf(stderr, "%s\n", saved.message.c_str());
                  return 2;
                }
                std::ofstream check(first_model_path + ".txt");
                check.precision(12);
                check << "task " << task << "\nepisodes " << eval_episodes << "\nfirst_seed "
                      << first_eval_seed << "\nnormalized_score " << score << "\n";
                check.flush();
                if (!check) {
                  std::fprintf(stderr, "cannot write %s.txt\n", first_model_path.c_str());
                  return 2;
                }
                first_model_saved = true;
              }
            } else {
              std::fprintf(stderr, "%s/%s/LfD(%d)/%s seed %d: %s\n", task.c_str(), regime.c_str(),
                           demo_episodes, algorithm.c_str(), seed, result.message.c_str());
            }
            cells[{task, regime, demo_text, algorithm}].seed_scores.push_back(score);
            for (const core::LossRecord& record : result.history) {
              for (const auto& [metric, value] : record.values) {
                metrics << task << "," << regime << "," << demo_episodes << "," << algorithm << ","
                        << seed << "," << record.phase << "," << record.step << "," << metric << ","
                        << value << "\n";
              }
            }
            csv << task << "," << regime << "," << demo_episodes << "," << algorithm << "," << seed
                << "," << mean_return << "," << score << ","
                << (result.has_weight_statistics ? result.weights.separation_auc : std::nan(""))
                << "," << seconds << "\n";
            csv.flush();
            std::printf("%-9s %-13s LfD(%d) %-26s seed %d  score %7.1f  (%.1f s)", task.c_str(),
                        regime.c_str(), demo_episodes, algorithm.c_str(), seed, score, seconds);
            if (result.has_weight_statistics) {
              const core::WeightStatistics& w = result.weights;
              std::printf("  weights: demo %.2f sub %.2f low %.2f high %.2f auc %.3f",
                          w.demonstration_mean, w.suboptimal_mean, w.fraction_clipped_low,
                          w.fraction_clipped_high, w.separation_auc);
            }
            std::printf("\n");
            std::fflush(stdout);
          }
        }
      }
    }
  }

  // the Markdown table: one row per (task, regime, demos), one column per algorithm
  std::ostringstream table;
  table << "| task | regime | demos |";
  for (const auto& algorithm : algorithms)
    table << " " << algorithm << " |";
  table << "\n|---|---|---|";
  for (std::size_t i = 0; i < algorithms.size(); ++i)
    table << "---|";
  table << "\n";
  for (const std::string& task : tasks) {
    for (const std::string& regime : regimes) {
      for (const std::string& demo_text : demos) {
        table << "| " << task << " | " << regime << " | LfD(" << demo_text << ") |";
        for (const auto& algorithm : algorithms) {
          const auto& scores = cells[{task, regime, demo_text, algorithm}].seed_scores;
          char text[64];
          const core::MeanStd summary = core::mean_and_std(scores);
          std::snprintf(text, sizeof(text), " %.1f ± %.1f |", summary.mean, summary.std);
          table << text;
        }
        table << "\n";
      }
    }
  }
  std::ofstream(output + "/results.md") << table.str();
  std::printf(
      "\nnormalised score (final policy), mean ± std over %d training seeds, %d "
      "evaluation episodes each:\n\n%s",
      seeds, eval_episodes, table.str().c_str());
  return 0;
}
