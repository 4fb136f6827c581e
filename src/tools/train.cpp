// adr_train: trains a policy from rosbags into a model file, without a roscore.
//   adr_train --demo-bags demos.bag --suboptimal-bags logs.bag --output model.adr
// See --help and docs/training.md.
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "adr_imitation/core/progress_reporter.h"
#include "adr_imitation/ingest/training_job.h"

namespace {

using namespace adr_imitation;

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitTrainingFailed = 3;
constexpr int kExitCancelled = 4;

std::atomic<bool> g_cancel{false};

void on_signal(int) {
  g_cancel.store(true);
}

void usage(std::FILE* out) {
  std::string algorithms;  // the registry's names (core/trainer_algorithms.h)
  for (const std::string& name : core::algorithm_names())
    algorithms += (algorithms.empty() ? "" : " | ") + name;
  std::fprintf(
      out,
      "usage: adr_train --demo-bags BAG [BAG ...] [--suboptimal-bags BAG [BAG ...]]\n"
      "                 --output MODEL [options]\n"
      "Trains a policy from rosbags (no roscore needed) and writes a model file, its validation\n"
      "report (MODEL.report.txt) and one metrics CSV per phase (MODEL.<phase>.csv).\n"
      "\n"
      "options:\n"
      "  --demo-bags BAG...        demonstration bags (expert data, D*)\n"
      "  --suboptimal-bags BAG...  suboptimal / mixed-quality bags (D^)\n"
      "  --data-spec FILE          data spec YAML (config/data_spec_template.yaml); default:\n"
      "                            the simulator's bags as written by `collect`\n"
      "  --config FILE             training config YAML (config/training_template.yaml):\n"
      "                            `preset:` plus any hyperparameter key\n"
      "  --preset NAME             default | reference | quick (applied before --config keys)\n"
      "  --algorithm NAME          %s\n"
      "                            (default adr_no_ade: ADR without ADE)\n"
      "  --weight-mode NAME        stable_clipped | stable_exponential | reference_batch_mean |\n"
      "                            reference_per_sample\n"
      "  --set KEY=VALUE           any hyperparameter (repeatable; wins over --config)\n"
      "  --seed N                  random seed (same as --set seed=N)\n"
      "  --output MODEL            the model file to write (atomically)\n"
      "  --report-only             ingest and print the validation report; train nothing\n"
      "  --print-config            print the resolved hyperparameters and exit\n"
      "  --progress MODE           auto (bar on a terminal, lines otherwise) | bar | lines |\n"
      "                            none\n"
      "  --quiet                   only errors and the final summary\n"
      "  -h, --help                this text\n"
      "\n"
      "exit codes:\n"
      "  0  success (model written)\n"
      "  2  bad input: arguments, data spec, training config, bags (missing, not a bag,\n"
      "     truncated, corrupted, missing topic, wrong type, ...), dataset validation, output\n"
      "     path; nothing is written\n"
      "  3  training failed: the loss diverged (NaN/Inf) or the model could not be written;\n"
      "     an existing model file is left untouched\n"
      "  4  cancelled (SIGINT/SIGTERM); nothing is written\n",
      algorithms.c_str());
}

// Progress display: a bar on a terminal (redrawn at most every 0.1 s), otherwise a line per
// phase every 5 s of steady time plus its first and last report (core/progress_reporter.h).
class ProgressPrinter {
 public:
  enum class Mode { kBar, kLines, kNone };
  explicit ProgressPrinter(Mode mode) : mode_(mode), throttle_(mode == Mode::kBar ? 0.1 : 5.0) {}

  void operator()(const core::Progress& p) {
    if (mode_ == Mode::kNone || !throttle_.due(p))
      return;
    if (mode_ == Mode::kLines) {
      std::fprintf(stderr, "%s\n", core::progress_line(p).c_str());
      std::fflush(stderr);
      return;
    }
    std::string losses;
    for (const auto& [name, value] : p.losses) {
      char item[96];
      std::snprintf(item, sizeof(item), " %s %.4g", name.c_str(), value);
      losses += item;
    }
    const int width = 24;
    const int filled =
        p.total > 0 ? static_cast<int>(width * static_cast<double>(p.step) / p.total) : width;
    std::string bar(filled, '#');
    bar += std::string(width - filled, '-');
    const double eta = core::phase_eta_seconds(p);
    char eta_text[32] = "   ?";
    if (!std::isnan(eta))
      std::snprintf(eta_text, sizeof(eta_text), "%4.0f", eta);
    // phases that run side by side share the line; a phase's last report keeps its bar
    std::fprintf(stderr, "\r%-14s [%s] %7lld/%-7lld%s  ETA %ss   ", p.phase.c_str(), bar.c_str(),
                 static_cast<long long>(p.step), static_cast<long long>(p.total), losses.c_str(),
                 eta_text);
    bar_open_ = true;
    if (p.step >= p.total)
      finish_bar();
    std::fflush(stderr);
  }

  void finish_bar() {
    if (bar_open_)
      std::fprintf(stderr, "\n");
    bar_open_ = false;
  }

 private:
  Mode mode_;
  core::ProgressThrottle throttle_;
  bool bar_open_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> demo_bags, suboptimal_bags, overrides;
  std::string spec_path, config_path, preset, output, progress_mode = "auto";
  bool report_only = false, print_config = false, quiet = false;

  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc || std::string(argv[i + 1]).rfind("--", 0) == 0) {
        std::fprintf(stderr, "adr_train: %s needs a value\n", arg.c_str());
        std::exit(kExitBadInput);
      }
      return argv[++i];
    };
    const auto values = [&](std::vector<std::string>& out) {
      const std::size_t before = out.size();
      while (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0)
        out.push_back(argv[++i]);
      if (out.size() == before) {
        std::fprintf(stderr, "adr_train: %s needs at least one bag\n", arg.c_str());
        std::exit(kExitBadInput);
      }
    };
    if (arg == "--demo-bags") {
      values(demo_bags);
    } else if (arg == "--suboptimal-bags") {
      values(suboptimal_bags);
    } else if (arg == "--data-spec") {
      spec_path = value();
    } else if (arg == "--config") {
      config_path = value();
    } else if (arg == "--preset") {
      preset = value();
    } else if (arg == "--algorithm") {
      overrides.push_back("algorithm=" + value());
    } else if (arg == "--weight-mode") {
      overrides.push_back("weight_mode=" + value());
    } else if (arg == "--set") {
      overrides.push_back(value());
    } else if (arg == "--seed") {
      overrides.push_back("seed=" + value());
    } else if (arg == "--output" || arg == "-o") {
      output = value();
    } else if (arg == "--progress") {
      progress_mode = value();
    } else if (arg == "--report-only") {
      report_only = true;
    } else if (arg == "--print-config") {
      print_config = true;
    } else if (arg == "--quiet" || arg == "-q") {
      quiet = true;
    } else if (arg == "--help" || arg == "-h") {
      usage(stdout);
      return kExitOk;
    } else {
      std::fprintf(stderr, "adr_train: unknown argument '%s' (see --help)\n", arg.c_str());
      return kExitBadInput;
    }
  }

  // hyperparameters: preset, then the config file, then --set
  core::TrainerConfig config;
  if (!preset.empty() && !core::TrainerConfig::from_preset(preset, &config)) {
    std::fprintf(stderr, "adr_train: --preset: unknown preset '%s' (default, reference, quick)\n",
                 preset.c_str());
    return kExitBadInput;
  }
  // the preset the report compares the hyperparameters with: the last one applied
  std::string chosen_preset = preset.empty() ? "default" : preset;
  std::string error;
  if (!config_path.empty())
    error = ingest::load_training_config(config_path, &config, &chosen_preset);
  if (error.empty())
    error = ingest::apply_overrides(overrides, &config, &chosen_preset);
  if (error.empty())
    error = config.validate();
  if (!error.empty()) {
    std::fprintf(stderr, "adr_train: %s\n", error.c_str());
    return kExitBadInput;
  }
  if (print_config) {
    for (const auto& [key, value] : config.to_key_values())
      std::printf("%s: %s\n", key.c_str(), value.c_str());
    return kExitOk;
  }

  // the data spec (its own bag lists are added to the command line's)
  ingest::DataSpec spec = ingest::default_data_spec();
  if (!spec_path.empty()) {
    const ingest::DataSpecResult loaded = ingest::load_data_spec(spec_path);
    if (!loaded.ok) {
      std::fprintf(stderr, "adr_train: %s\n", loaded.error.c_str());
      return kExitBadInput;
    }
    spec = loaded.spec;
  }
  demo_bags.insert(demo_bags.end(), spec.demonstration_bags.begin(), spec.demonstration_bags.end());
  suboptimal_bags.insert(suboptimal_bags.end(), spec.suboptimal_bags.begin(),
                         spec.suboptimal_bags.end());
  if (demo_bags.empty()) {
    std::fprintf(stderr, "adr_train: no demonstration bags (--demo-bags or bags.demonstrations)\n");
    return kExitBadInput;
  }

  if (report_only) {
    const ingest::IngestionResult result = ingest::ingest_bags(spec, demo_bags, suboptimal_bags);
    std::cout << result.report.to_text();
    if (!result.ok) {
      std::fprintf(stderr, "adr_train: %s\n", result.error.c_str());
      return kExitBadInput;
    }
    return kExitOk;
  }
  if (output.empty()) {
    std::fprintf(stderr, "adr_train: --output is required (see --help)\n");
    return kExitBadInput;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  ProgressPrinter::Mode mode = ProgressPrinter::Mode::kLines;
  if (quiet || progress_mode == "none")
    mode = ProgressPrinter::Mode::kNone;
  else if (progress_mode == "bar" || (progress_mode == "auto" && ::isatty(STDERR_FILENO)))
    mode = ProgressPrinter::Mode::kBar;
  else if (progress_mode != "lines" && progress_mode != "auto") {
    std::fprintf(stderr, "adr_train: --progress must be auto, bar, lines or none\n");
    return kExitBadInput;
  }
  ProgressPrinter printer(mode);

  ingest::TrainingRequest request;
  request.spec = spec;
  request.demonstration_bags = demo_bags;
  request.suboptimal_bags = suboptimal_bags;
  request.config = config;
  request.preset = chosen_preset;
  request.output_path = output;
  const ingest::TrainingOutcome outcome = ingest::run_training_job(
      request, [&](const core::Progress& p) { printer(p); }, &g_cancel,
      [&](const std::string& line) {
        if (!quiet) {
          printer.finish_bar();
          std::cout << line << (line.empty() || line.back() != '\n' ? "\n" : "") << std::flush;
        }
      });
  printer.finish_bar();
  switch (outcome.status) {
    case ingest::JobStatus::kSucceeded:
      std::cout << outcome.summary;
      for (const std::string& path : outcome.csv_paths)
        std::cout << "  metrics " << path << "\n";
      return kExitOk;
    case ingest::JobStatus::kBadInput:
      std::fprintf(stderr, "adr_train: %s\n", outcome.message.c_str());
      return kExitBadInput;
    case ingest::JobStatus::kTrainingFailed:
      std::fprintf(stderr, "adr_train: %s\n", outcome.message.c_str());
      return kExitTrainingFailed;
    case ingest::JobStatus::kCancelled:
      std::fprintf(stderr, "adr_train: %s; nothing written\n", outcome.message.c_str());
      return kExitCancelled;
  }
  return kExitTrainingFailed;
}
