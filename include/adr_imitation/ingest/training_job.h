// One training run from bags to a model file, shared by the `adr_train` CLI and the trainer
// node: ingestion, training, the model file (with the data spec and the ingestion summary),
// the validation report and a metrics CSV per phase beside it, and a final summary.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "adr_imitation/core/trainer.h"
#include "adr_imitation/core/trainer_config.h"
#include "adr_imitation/ingest/bag_ingest.h"
#include "adr_imitation/ingest/data_spec.h"

namespace adr_imitation::ingest {

/// Applies a training config in YAML to `config`: an optional `preset: default|reference|quick`
/// (applied first, whatever its position), then any key of core::TrainerConfig::to_key_values()
/// (lists like vae_hidden as YAML lists or "256,256"). Returns "" or an error naming the key.
/// With `preset` not null, a preset the text applies is written there (left as it was
/// otherwise).
std::string parse_training_config(const std::string& yaml_text, core::TrainerConfig* config,
                                  std::string* preset = nullptr);
/// Reads a training-config file and applies it; errors are prefixed with the path. `preset` as
/// for parse_training_config().
std::string load_training_config(const std::string& path, core::TrainerConfig* config,
                                 std::string* preset = nullptr);
/// Applies "key=value" overrides (e.g. from --set); "" or an error naming the key. With
/// `preset` not null, the last "preset=NAME" among them is written there.
std::string apply_overrides(const std::vector<std::string>& overrides, core::TrainerConfig* config,
                            std::string* preset = nullptr);

/// The preset ("default", "reference", "quick") from which `config` differs in the fewest keys
/// (the first of them on a tie): the preset a configuration was most likely made from, when
/// that is not known.
std::string closest_preset(const core::TrainerConfig& config);

/// What to train.
struct TrainingRequest {
  DataSpec spec;
  std::vector<std::string> demonstration_bags;
  std::vector<std::string> suboptimal_bags;
  core::TrainerConfig config;
  /// The preset `config` was made from ("default", "reference", "quick"): the report lists every
  /// hyperparameter that differs from it. "" = closest_preset(config).
  std::string preset;
  /// The model file; report and CSVs are written beside it. A relative path is taken from the
  /// process's working directory (the trainer node makes it absolute first, from ~output_dir).
  std::string output_path;
};

/// "" when a model can be written at `path`, otherwise why not: "no output path given for the
/// model", "output directory '<dir>' does not exist", "output directory '<dir>' is not
/// writable", "output path '<path>' is a directory, not a file".
std::string check_output_path(const std::string& path);

/// The checks of a request that need neither ingestion nor training, in this order: the output
/// path (check_output_path()), the training config (core::TrainerConfig::validate(), prefixed
/// "training config: "), the preset's name ("training config: unknown preset 'x' (default,
/// reference, quick)"), that bc_top gets a return for every episode it ranks (with
/// reward.source episode_return every role with bags must split at the marker topic: "bc_top
/// ranks every episode by its return, and the demonstration bags' episodes have none: ..."), and
/// that every bag opens as a rosbag (check_bag_opens(): "bag '<path>': cannot open: No such
/// file or directory", ...). "" or the first problem.
/// run_training_job() runs them first; the trainer node runs them before it accepts a goal.
std::string check_training_request(const TrainingRequest& request);

enum class JobStatus {
  kSucceeded,
  kBadInput,        ///< bags, data spec, config or output path unusable (nothing written)
  kTrainingFailed,  ///< training diverged or the model could not be written (nothing written)
  kCancelled,       ///< the cancel flag was raised (nothing written)
};

const char* job_status_name(JobStatus status);

/// The share of the total regression weight that one bag or one episode carries.
struct WeightShare {
  std::size_t bag = 0;            ///< index into IngestionReport::bags
  std::int64_t episode = -1;      ///< index of the episode in its bag (KeptEpisode); -1 = the bag
  double start = 0.0, end = 0.0;  ///< the episode's time span (episodes only)
  std::int64_t samples = 0;
  double share = 0.0;        ///< of the total weight, in [0, 1]
  double mean_weight = 0.0;  ///< mean weight of its samples
};

/// How the regression weight of a training spreads over the bags and the episodes.
struct WeightShares {
  std::vector<WeightShare> bags;      ///< every bag, in the report's order
  std::vector<WeightShare> episodes;  ///< every episode, in the dataset's order
  bool empty() const { return bags.empty(); }
};

/// The weight shares of `weights` (one per sample of the dataset whose episode ids are
/// `episode_ids`, as ingestion made it with `report`), per bag and per episode. Empty when the
/// sizes do not match, an episode id is not one of the report's or the weights sum to <= 0.
WeightShares weight_shares(const IngestionReport& report,
                           const std::vector<std::int64_t>& episode_ids,
                           const Eigen::VectorXf& weights);

/// The report's text of `shares` (an empty string for empty shares): a line per bag, then the
/// top 5 and bottom 5 episodes by mean weight, each named by its bag and its episode as the
/// validation report names them ("bag 'a.bag' episode 3 (t 1.000-5.000, 200 pairs)"), every
/// line indented by two spaces.
std::string describe_weight_shares(const IngestionReport& report, const WeightShares& shares);

/// The report and every CSV beside a model name it by the CRC-32 of its file (the policy
/// server's "model crc32"), so that one left from an earlier model is recognisable: the report
/// starts with "model crc32 <8 hex digits> <model path>", each CSV has a last column
/// "model_crc32" holding it.
struct TrainingOutcome {
  JobStatus status = JobStatus::kSucceeded;
  std::string message;                 ///< the error, or "wrote <absolute model path>"
  std::string model_path;              ///< absolute
  std::string model_crc32;             ///< CRC-32 of the model file written (8 hex digits)
  std::string report_path;             ///< <model>.report.txt
  std::vector<std::string> csv_paths;  ///< <model>.<phase>.csv
  IngestionReport report;
  core::TrainingResult training;  ///< phases, history, weight statistics (model moved out)
  /// The preset the configuration was compared with (TrainingRequest::preset, or the closest)
  /// and every hyperparameter that differs from it; the summary lists them ("weight_temperature
  /// = 4 (default 1)"), the model's training config holds the preset as key "preset".
  std::string preset;
  std::vector<core::ConfigDifference> changed;
  /// The regression weight per bag and per episode, for the algorithms with per-sample weights
  /// (ADR's stable modes, DemoDICE, DWBC); empty otherwise. In the summary.
  WeightShares shares;
  std::string summary;    ///< multi-line final summary (dataset, settings, weights, losses, time)
  core::Metrics metrics;  ///< the model file's metrics (training and ingestion)
  bool ok() const { return status == JobStatus::kSucceeded; }
};

/// Stages reported through the log callback: "ingesting", "training", "saving".
using LogCallback = std::function<void(const std::string& line)>;

/// Runs the whole job. A failure (any status but kSucceeded) leaves every existing file,
/// including a previous model at output_path, untouched. `progress` receives the trainer's
/// progress; `log` (optional) human-readable lines (the ingestion report among them);
/// `cancel` is polled during ingestion and training.
TrainingOutcome run_training_job(const TrainingRequest& request,
                                 const core::ProgressCallback& progress = {},
                                 const std::atomic<bool>* cancel = nullptr,
                                 const LogCallback& log = {});

}  // namespace adr_imitation::ingest
