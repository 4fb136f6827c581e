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
std::string parse_training_config(const std::string& yaml_text, core::TrainerConfig* config);
/// Reads a training-config file and applies it; errors are prefixed with the path.
std::string load_training_config(const std::string& path, core::TrainerConfig* config);
/// Applies "key=value" overrides (e.g. from --set); "" or an error naming the key.
std::string apply_overrides(const std::vector<std::string>& overrides, core::TrainerConfig* config);

/// What to train.
struct TrainingRequest {
  DataSpec spec;
  std::vector<std::string> demonstration_bags;
  std::vector<std::string> suboptimal_bags;
  core::TrainerConfig config;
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
/// "training config: "), and that every bag opens as a rosbag (check_bag_opens(): "bag
/// '<path>': cannot open: No such file or directory", ...). "" or the first problem.
/// run_training_job() runs them first; the trainer node runs them before it accepts a goal.
std::string check_training_request(const TrainingRequest& request);

enum class JobStatus {
  kSucceeded,
  kBadInput,        ///< bags, data spec, config or output path unusable (nothing written)
  kTrainingFailed,  ///< training diverged or the model could not be written (nothing written)
  kCancelled,       ///< the cancel flag was raised (nothing written)
};

const char* job_status_name(JobStatus status);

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
  std::string summary;            ///< multi-line final summary (dataset, weights, losses, time)
  core::Metrics metrics;          ///< the model file's metrics (training and ingestion)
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
