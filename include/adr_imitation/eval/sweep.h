// The benchmark sweep as independent cells: one cell is one training (task, data regime,
// demonstration count, algorithm, seed) followed by its closed-loop evaluation. Each cell writes
// its own record file, atomically and with a checksum, so a sweep can run as one process, as
// one process per cell (a Slurm job array), or in pieces after a pre-emption, and the merge
// gives the same table. ROS-free.
//
// Layout of a sweep's output directory:
//   cells/<cell id>.record   one per finished cell (what run_cell() measured)
//   logs/<cell id>.log       a cell's output when it ran as its own job
//   results.csv, results.md, metrics.csv   written by merge_sweep()
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "adr_imitation/core/dataset.h"
#include "adr_imitation/core/model.h"
#include "adr_imitation/core/trainer_config.h"
#include "adr_imitation/eval/experiment.h"
#include "adr_imitation/sim/environment.h"

namespace adr_imitation::eval {

/// What a sweep trains and evaluates. The cells are the product of the lists and the seeds.
struct SweepSpec {
  std::vector<std::string> tasks;       ///< built-in task names
  std::vector<std::string> regimes;     ///< regime_names() entries
  std::vector<int> demos;               ///< demonstration episodes per cell
  std::vector<std::string> algorithms;  ///< "algorithm[:weight_mode]"
  int seeds = 3;                        ///< training seeds 0 .. seeds-1
  int suboptimal_episodes = 40;         ///< auxiliary episodes of every dataset
  int eval_episodes = 10;               ///< closed-loop episodes of every evaluation
  core::TrainerConfig base;             ///< training parameters shared by every cell
};

/// One training and its evaluation.
struct SweepCell {
  int index = 0;  ///< position in enumerate_cells()
  std::string task, regime;
  int demos = 0;
  std::string algorithm;
  int seed = 0;
  /// File-name-safe identity, independent of the position:
  /// "pendulum.medium.LfD5.adr-stable_clipped.seed0".
  std::string id() const;
};

/// The cells in the order of the table: task, regime, demos, seed, algorithm (the innermost),
/// so the cells that share a dataset are neighbours.
std::vector<SweepCell> enumerate_cells(const SweepSpec& spec);

/// Checks the spec's lists (known regimes and tasks, parsable algorithms, counts >= 1). Returns
/// "" or the first problem ("unknown algorithm 'foo'").
std::string check_spec(const SweepSpec& spec);

/// Hex digest of everything besides the cell that decides a cell's result: the training
/// parameters (without the seed, which each cell sets), the auxiliary and evaluation episode
/// counts. A record made under another configuration is never merged into this one.
std::string configuration_digest(const SweepSpec& spec);

/// Hex digest of the running build: the executable and the package's and MuJoCo's shared
/// libraries loaded by it, read at the first call (call it early). Records made by another
/// build are not merged either: the trainer is deterministic only for one build.
std::string build_digest();

/// A finished cell: what the merge needs.
struct CellRecord {
  SweepCell cell;
  std::string configuration, build;  ///< the digests the cell ran under
  bool trained = false;              ///< false: the training failed with `message`
  std::string message;
  double mean_return = 0.0, normalized_score = 0.0;
  double weight_auc = 0.0;  ///< NaN without weight statistics
  double train_seconds = 0.0;
  /// The loss history: (phase, step, metric, value).
  struct Loss {
    std::string phase;
    std::int64_t step = 0;
    std::string metric;
    double value = 0.0;
  };
  std::vector<Loss> history;
};

/// The cell's dataset: make_task_dataset() of its regime and demos, with the sweep's auxiliary
/// episodes and the data seed cell.seed + 1, on `env` (the cell's task). False with `error`.
/// `origins` (may be null) receives each sample's origin for the weight diagnostic.
bool make_cell_dataset(sim::Environment& env, const SweepSpec& spec, const SweepCell& cell,
                       core::Dataset& dataset, std::string& error,
                       SampleOrigins* origins = nullptr);

/// The seed of the cell's first evaluation episode (900000 + 100 * seed; the episodes count
/// up from it).
std::uint64_t evaluation_seed(const SweepCell& cell);

/// Trains and evaluates one cell on `dataset` (make_cell_dataset()). Writes the trained model
/// to `model_out` when it is not null and the training succeeded. With `origins` and per-sample
/// weights (every weighting algorithm), the history also holds the weight diagnostic: phase
/// "weight_share", step 0, one metric per entry of weight_shares().
CellRecord run_cell(const SweepSpec& spec, const SweepCell& cell, sim::Environment& env,
                    const core::Dataset& dataset, core::Model* model_out = nullptr,
                    const SampleOrigins* origins = nullptr);

/// The record as text: a header, the fields, the history, and a CRC-32 of everything before
/// it on the last line. Doubles are written exactly (17 significant digits).
std::string encode_record(const CellRecord& record);

/// Parses encode_record()'s text. False with `error` set ("checksum mismatch", "truncated",
/// "line 4: ...") for anything else.
bool decode_record(const std::string& text, CellRecord& record, std::string& error);

/// <output>/cells/<cell id>.record and <output>/logs/<cell id>.log.
std::string record_path(const std::string& output, const SweepCell& cell);
std::string log_path(const std::string& output, const SweepCell& cell);

/// Writes the record atomically (creating <output>/cells). Returns "" or what failed.
std::string write_record(const std::string& output, const CellRecord& record);

/// The state of a cell's record in an output directory.
enum class RecordState {
  kMissing,   ///< no record: never ran, still running, or died
  kCorrupt,   ///< unreadable or checksum mismatch: runs again
  kForeign,   ///< complete, but of another configuration or build, or another cell
  kComplete,  ///< complete and of this sweep
};

/// Reads the cell's record. `why` says what is wrong for kCorrupt and kForeign
/// ("made under configuration 1a2b..., this sweep is 3c4d...").
RecordState read_record(const std::string& output, const SweepCell& cell,
                        const std::string& configuration, const std::string& build,
                        CellRecord& record, std::string& why);

/// What merge_sweep() found.
struct MergeSummary {
  int complete = 0;         ///< cells with a record of this sweep (trained or failed)
  int training_failed = 0;  ///< of those, trainings that failed (reported, with the message)
  /// Cells without a usable record: "<cell id>: <state> (log: <path>)".
  std::vector<std::string> incomplete;
  std::string table;  ///< the text of results.md
  std::string error;  ///< a write failure; "" otherwise
  bool all_complete() const { return incomplete.empty() && error.empty(); }
};

/// Merges the records of every cell into <output>/results.csv (one row per cell, with its
/// status and, when it is not "ok", the log path), results.md (the table of means ± std over
/// seeds, then the cells that failed or are missing) and metrics.csv (the loss histories), all
/// written atomically. Missing or foreign cells are reported, never silently dropped.
MergeSummary merge_sweep(const std::string& output, const SweepSpec& spec);

}  // namespace adr_imitation::eval
