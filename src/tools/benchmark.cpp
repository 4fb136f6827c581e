// The in-process benchmark table: for every task, data regime and demonstration count, trains
// every algorithm for several seeds and evaluates the final policy in closed loop (same
// environment code as the simulator node, no ROS). Every training is a cell with its own record
// file (eval/sweep.h), so the sweep resumes where it stopped and runs as one job per cell on a
// cluster; the merge writes results.csv, results.md and metrics.csv.
//   adr_benchmark [--tasks pendulum,cartpole] [--regimes medium,replay,...]
//                 [--demos 1,5] [--seeds 3] [--suboptimal-episodes 40] [--eval-episodes 10]
//                 [--algorithms adr:stable_clipped,...] [--preset default] [--set key=value]...
//                 [--list-cells | --pending | --cell N[,N...] | --merge]
//                 [--save-first-model PATH] [--output DIR]
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "adr_imitation/core/atomic_file.h"
#include "adr_imitation/core/model_file.h"
#include "adr_imitation/eval/experiment.h"
#include "adr_imitation/eval/sweep.h"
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

// a whole non-negative integer, or -1
int parse_count(const std::string& text) {
  if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos)
    return -1;
  return std::stoi(text);
}

const char* const kUsage =
    "usage: adr_benchmark [options]\n"
    "Trains every algorithm on every task x data regime x demonstration count for several\n"
    "seeds, evaluates each final policy in closed loop in-process, and writes results.csv,\n"
    "results.md and metrics.csv into the output directory. Each training is a cell with its\n"
    "own record (DIR/cells/<cell>.record): cells with a complete record of the same\n"
    "configuration and build are not run again, so an interrupted sweep resumes.\n"
    "  --tasks A,B               built-in tasks (default: all of them, as `collect --help`\n"
    "                            lists them)\n"
    "  --regimes A,B             medium, replay, medium_expert, the same with imperfect\n"
    "                            demonstrations (imperfect_medium, imperfect_replay,\n"
    "                            imperfect_medium_expert) and with failing ones\n"
    "                            (failing_medium, failing_replay, failing_medium_expert)\n"
    "                            (default all nine)\n"
    "  --demos 1,5               demonstration episodes per cell (default 1,5)\n"
    "  --seeds N                 training seeds per cell (default 3)\n"
    "  --suboptimal-episodes N   auxiliary episodes (default 40)\n"
    "  --eval-episodes N         closed-loop evaluation episodes per seed (default 10)\n"
    "  --algorithms A,B          algorithm[:weight_mode] list, e.g. "
    "adr_no_ade:stable_exponential;\n"
    "                            `default` is the product's default algorithm and weight mode\n"
    "                            in this build (default: ADR with ADE in every weight mode, ADR\n"
    "                            without ADE in both stable modes, bc_demo, bc_all, bc_top, dwbc,\n"
    "                            demodice)\n"
    "  --preset NAME             default, quick or reference (default: default)\n"
    "  --set key=value           any training parameter (repeatable)\n"
    "  --output DIR              (default benchmark_results)\n"
    "modes (default: run the cells without a record, then merge):\n"
    "  --list-cells              print 'index<TAB>cell id' of every cell; runs nothing\n"
    "  --pending                 print the indices of the cells without a complete record\n"
    "  --cell N[,N...]           run only these cells (indices of --list-cells), even when\n"
    "                            they have a record; no merge (one job of a job array)\n"
    "  --merge                   only merge the records into the tables\n"
    "  --save-first-model PATH   write the model of the first cell (first task, regime, demos\n"
    "                            and algorithm, seed 0) to PATH and its in-process evaluation\n"
    "                            (task, episodes, first seed, score) to PATH.txt, for a check\n"
    "                            of the same model through the ROS loop (runs that cell again\n"
    "                            if PATH does not exist)\n"
    "exit codes: 0 done, 1 a record or table could not be written, 2 bad arguments or records\n"
    "of another configuration or build in DIR, 3 merged with cells missing (listed)\n";

enum class Mode { kRunAndMerge, kListCells, kPending, kCells, kMerge };

struct Options {
  eval::SweepSpec spec;
  Mode mode = Mode::kRunAndMerge;
  std::vector<int> cell_indices;
  std::string output = "benchmark_results";
  std::string first_model_path;
};

// 0 on success, otherwise the exit code (the message is printed)
int parse_arguments(int argc, char** argv, Options& options) {
  eval::SweepSpec& spec = options.spec;
  spec.tasks = sim::builtin_task_names();
  spec.regimes = eval::regime_names();
  spec.demos = {1, 5};
  spec.algorithms = {"adr:stable_clipped",
                     "adr:stable_exponential",
                     "adr:reference_batch_mean",
                     "adr:reference_per_sample",
                     "adr_no_ade:stable_exponential",
                     "adr_no_ade:stable_clipped",
                     "bc_demo",
                     "bc_all",
                     "bc_top",
                     "dwbc",
                     "demodice"};
  core::KeyValues overrides;
  int modes = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    const bool has_value = i + 1 < argc;
    auto count = [&](int& target) {
      target = parse_count(argv[++i]);
      if (target < 0) {
        std::fprintf(stderr, "%s needs a whole number, got '%s'\n", flag.c_str(), argv[i]);
        return false;
      }
      return true;
    };
    if (flag == "--help" || flag == "-h") {
      std::fputs(kUsage, stdout);
      return -1;
    }
    if (flag == "--tasks" && has_value) {
      spec.tasks = split(argv[++i]);
    } else if (flag == "--regimes" && has_value) {
      spec.regimes = split(argv[++i]);
    } else if (flag == "--demos" && has_value) {
      spec.demos.clear();
      for (const std::string& text : split(argv[++i])) {
        spec.demos.push_back(parse_count(text));
        if (spec.demos.back() < 1) {
          std::fprintf(stderr, "--demos needs counts >= 1, got '%s'\n", text.c_str());
          return 2;
        }
      }
    } else if (flag == "--algorithms" && has_value) {
      spec.algorithms = split(argv[++i]);
    } else if (flag == "--seeds" && has_value) {
      if (!count(spec.seeds))
        return 2;
    } else if (flag == "--suboptimal-episodes" && has_value) {
      if (!count(spec.suboptimal_episodes))
        return 2;
    } else if (flag == "--eval-episodes" && has_value) {
      if (!count(spec.eval_episodes))
        return 2;
    } else if (flag == "--output" && has_value) {
      options.output = argv[++i];
    } else if (flag == "--save-first-model" && has_value) {
      options.first_model_path = argv[++i];
    } else if (flag == "--list-cells") {
      options.mode = Mode::kListCells;
      ++modes;
    } else if (flag == "--pending") {
      options.mode = Mode::kPending;
      ++modes;
    } else if (flag == "--merge") {
      options.mode = Mode::kMerge;
      ++modes;
    } else if (flag == "--cell" && has_value) {
      options.mode = Mode::kCells;
      ++modes;
      for (const std::string& text : split(argv[++i])) {
        const int index = parse_count(text);
        if (index < 0) {
          std::fprintf(stderr, "--cell needs cell indices, got '%s'\n", text.c_str());
          return 2;
        }
        options.cell_indices.push_back(index);
      }
    } else if (flag == "--preset" && has_value) {
      if (!core::TrainerConfig::from_preset(argv[++i], &spec.base)) {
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
  if (modes > 1) {
    std::fprintf(stderr, "--list-cells, --pending, --cell and --merge exclude each other\n");
    return 2;
  }
  const std::string config_error = spec.base.apply(overrides);
  if (!config_error.empty()) {
    std::fprintf(stderr, "%s\n", config_error.c_str());
    return 2;
  }
  const std::string spec_error = eval::check_spec(spec);
  if (!spec_error.empty()) {
    std::fprintf(stderr, "%s\n", spec_error.c_str());
    return 2;
  }
  return 0;
}

// Environments and datasets of the cells, loaded once and reused by the neighbouring cells that
// share them.
class CellRunner {
 public:
  CellRunner(const eval::SweepSpec& spec, std::string output)
      : spec_(spec), output_(std::move(output)) {}

  // Runs one cell and writes its record (also to `record_out` when not null); 0 or an exit
  // code (the message is printed).
  int run(const eval::SweepCell& cell, core::Model* model_out = nullptr,
          eval::CellRecord* record_out = nullptr) {
    if (cell.task != task_) {
      auto loaded = sim::Environment::load(sim::builtin_task_path(cell.task));
      if (!loaded.ok()) {
        std::fprintf(stderr, "%s\n", loaded.error.c_str());
        return 2;
      }
      env_ = std::move(loaded.env);
      task_ = cell.task;
      dataset_key_.clear();
    }
    const std::string key =
        cell.regime + "/" + std::to_string(cell.demos) + "/" + std::to_string(cell.seed);
    if (key != dataset_key_) {
      dataset_ = core::Dataset();
      std::string error;
      if (!eval::make_cell_dataset(*env_, spec_, cell, dataset_, error, &origins_)) {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 2;
      }
      dataset_key_ = key;
    }
    const eval::CellRecord record =
        eval::run_cell(spec_, cell, *env_, dataset_, model_out, &origins_);
    std::printf("%-9s %-13s LfD(%d) %-26s seed %d  score %7.1f  (%.1f s)", cell.task.c_str(),
                cell.regime.c_str(), cell.demos, cell.algorithm.c_str(), cell.seed,
                record.normalized_score, record.train_seconds);
    if (!record.trained)
      std::printf("  training failed: %s", record.message.c_str());
    else if (!std::isnan(record.weight_auc))
      std::printf("  weight auc %.3f", record.weight_auc);
    std::printf("\n");
    std::fflush(stdout);
    const std::string error = eval::write_record(output_, record);
    if (!error.empty()) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 1;
    }
    if (record_out)
      *record_out = record;
    return 0;
  }

 private:
  const eval::SweepSpec& spec_;
  std::string output_;
  std::string task_;
  std::unique_ptr<sim::Environment> env_;
  std::string dataset_key_;
  core::Dataset dataset_;
  eval::SampleOrigins origins_;  // of dataset_, for the weight diagnostic
};

// The cells without a complete record of this sweep. False (message printed) when a record of
// another configuration or build is in the way.
bool pending_cells(const Options& options, const std::vector<eval::SweepCell>& cells,
                   std::vector<eval::SweepCell>& pending) {
  const std::string configuration = eval::configuration_digest(options.spec);
  const std::string build = eval::build_digest();
  for (const eval::SweepCell& cell : cells) {
    eval::CellRecord record;
    std::string why;
    switch (eval::read_record(options.output, cell, configuration, build, record, why)) {
      case eval::RecordState::kComplete:
        break;
      case eval::RecordState::kForeign:
        std::fprintf(stderr,
                     "%s; the sweep in %s has another configuration or build: use another "
                     "--output, or remove %s/cells to start it again\n",
                     why.c_str(), options.output.c_str(), options.output.c_str());
        return false;
      case eval::RecordState::kCorrupt:
        std::fprintf(stderr, "%s: runs again\n", why.c_str());
        pending.push_back(cell);
        break;
      case eval::RecordState::kMissing:
        pending.push_back(cell);
        break;
    }
  }
  return true;
}

// Saves the first cell's model and its in-process evaluation for the ROS-loop check; PATH.txt,
// written last and atomically, says that both are there.
int save_first_model(const Options& options, const eval::SweepCell& first, CellRunner& runner) {
  const std::string& path = options.first_model_path;
  core::Model model;
  eval::CellRecord record;
  const int status = runner.run(first, &model, &record);
  if (status != 0)
    return status;
  if (!record.trained) {
    std::fprintf(stderr, "the first cell's training failed: no model for %s\n", path.c_str());
    return 0;
  }
  const core::FileStatus saved = core::save_model(path, model);
  if (!saved.ok) {
    std::fprintf(stderr, "%s\n", saved.message.c_str());
    return 1;
  }
  std::ostringstream check;
  check.precision(12);
  check << "task " << first.task << "\nepisodes " << options.spec.eval_episodes << "\nfirst_seed "
        << eval::evaluation_seed(first) << "\nnormalized_score " << record.normalized_score << "\n";
  const std::string error = core::write_file_atomically(path + ".txt", check.str());
  if (!error.empty()) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  return 0;
}

int merge(const Options& options) {
  const eval::MergeSummary summary = eval::merge_sweep(options.output, options.spec);
  if (!summary.error.empty()) {
    std::fprintf(stderr, "%s\n", summary.error.c_str());
    return 1;
  }
  std::printf(
      "\nnormalised score (final policy), mean ± std over %d training seeds, %d "
      "evaluation episodes each:\n\n%s",
      options.spec.seeds, options.spec.eval_episodes, summary.table.c_str());
  if (!summary.incomplete.empty()) {
    std::fprintf(stderr, "%zu of %zu cells have no result:\n", summary.incomplete.size(),
                 summary.incomplete.size() + summary.complete);
    for (const std::string& line : summary.incomplete)
      std::fprintf(stderr, "  %s\n", line.c_str());
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  eval::build_digest();  // of the files this process loaded, before anything can rebuild them
  Options options;
  const int parsed = parse_arguments(argc, argv, options);
  if (parsed != 0)
    return parsed < 0 ? 0 : parsed;
  const std::vector<eval::SweepCell> cells = eval::enumerate_cells(options.spec);

  switch (options.mode) {
    case Mode::kListCells:
      for (const eval::SweepCell& cell : cells)
        std::printf("%d\t%s\n", cell.index, cell.id().c_str());
      return 0;
    case Mode::kPending: {
      std::vector<eval::SweepCell> pending;
      if (!pending_cells(options, cells, pending))
        return 2;
      for (const eval::SweepCell& cell : pending)
        std::printf("%d\n", cell.index);
      return 0;
    }
    case Mode::kCells: {
      CellRunner runner(options.spec, options.output);
      for (int index : options.cell_indices) {
        if (index >= static_cast<int>(cells.size())) {
          std::fprintf(stderr, "no cell %d: the sweep has %zu cells (0 .. %zu)\n", index,
                       cells.size(), cells.size() - 1);
          return 2;
        }
        const int status = runner.run(cells[index]);
        if (status != 0)
          return status;
      }
      return 0;
    }
    case Mode::kMerge:
      return merge(options);
    case Mode::kRunAndMerge:
      break;
  }

  std::vector<eval::SweepCell> pending;
  if (!pending_cells(options, cells, pending))
    return 2;
  CellRunner runner(options.spec, options.output);
  const bool save_first =
      !options.first_model_path.empty() && !std::ifstream(options.first_model_path + ".txt").good();
  if (save_first) {
    const int status = save_first_model(options, cells.front(), runner);
    if (status != 0)
      return status;
  }
  if (pending.size() < cells.size())
    std::printf("%zu of %zu cells have a record in %s and are not run again\n",
                cells.size() - pending.size(), cells.size(), options.output.c_str());
  for (const eval::SweepCell& cell : pending) {
    if (save_first && cell.index == 0)
      continue;
    const int status = runner.run(cell);
    if (status != 0)
      return status;
  }
  return merge(options);
}
