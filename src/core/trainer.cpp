// core::train(): the preparation shared by every algorithm and the order of the phases. What
// an algorithm does differently is behind training::TrainingAlgorithm (one file per family in
// src/core/training/, registered in core/trainer_algorithms.h).
#include "adr_imitation/core/trainer.h"

#include "adr_imitation/core/thread_pool.h"
#include "adr_imitation/core/threading.h"
#include "training/training_run.h"

namespace adr_imitation::core {
namespace {

using training::TrainingAlgorithm;
using training::TrainingRun;

// Validates the configuration and the dataset, chooses the policy's samples, sets the product
// threads and normalises the data into run.states / run.actions. `entry` is
// config.algorithm's registry entry (null when it has none).
bool prepare(TrainingRun& run, const TrainingAlgorithm* entry) {
  const TrainerConfig& config = run.config;
  const Dataset& dataset = run.dataset;
  const std::string config_error = config.validate();
  if (!config_error.empty()) {
    return run.fail(TrainingStatus::kInvalidConfig, "invalid training config: " + config_error);
  }
  if (entry == nullptr) {
    return run.fail(TrainingStatus::kInvalidConfig,
                    "invalid training config: algorithm " +
                        std::to_string(static_cast<int>(config.algorithm)) + " is not registered");
  }
  const TrainingAlgorithm& algorithm = *entry;
  const ValidationReport report = validate(dataset);
  run.result.warnings = report.warnings;
  if (!report.ok()) {
    std::string message = "invalid dataset:";
    for (const auto& error : report.errors)
      message += "\n  " + error;
    return run.fail(TrainingStatus::kInvalidData, message);
  }
  run.demo = dataset.indices_of(Source::kDemonstration);
  run.suboptimal = dataset.indices_of(Source::kSuboptimal);
  if (algorithm.needs_density_models() && run.suboptimal.empty()) {
    return run.fail(TrainingStatus::kInvalidData,
                    std::string("invalid dataset:\n  ") + algorithm_name(config.algorithm) +
                        " needs suboptimal (auxiliary) samples to fit P^, and there are none");
  }
  if (!algorithm.select_policy_pool(run))
    return false;
  configure_threads(config.threads > 0 ? config.threads : available_cores());
  run.normalizer = Normalizer::fit(dataset, config.action_margin, &run.result.warnings);
  run.states = run.normalizer.normalize_states(dataset.observations);
  run.actions = run.normalizer.normalize_actions(dataset.actions);
  return true;
}

}  // namespace

TrainingResult train(const Dataset& dataset, const TrainerConfig& config,
                     const ProgressCallback& progress, const std::atomic<bool>* cancel) {
  TrainingRun run(dataset, config, progress, cancel);
  const TrainingAlgorithm* algorithm = training::find_training_algorithm(config.algorithm);
  if (!prepare(run, algorithm) || !algorithm->train_weights(run))
    return std::move(run.result);
  training::initialize_policy(run);
  if (!algorithm->train_policy(run))
    return std::move(run.result);
  training::assemble_model(run, algorithm->needs_density_models());
  return std::move(run.result);
}

}  // namespace adr_imitation::core
