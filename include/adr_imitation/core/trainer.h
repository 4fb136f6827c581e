// The training pipeline: validation, normalisation, the two density models (with ADE), the
// per-sample weights and the (weighted) regression of the policy, or one of the BC baselines.
// train() is src/core/trainer.cpp; its phases and the algorithms (one file per family, behind
// one interface) are src/core/training/, registered in core/trainer_algorithms.h.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "adr_imitation/core/dataset.h"
#include "adr_imitation/core/model.h"
#include "adr_imitation/core/trainer_config.h"
#include "adr_imitation/core/weighting.h"

namespace adr_imitation::core {

/// Phase names, in the order they run.
inline constexpr const char* kPhaseSuboptimalVae = "vae_suboptimal";
inline constexpr const char* kPhaseExpertVae = "vae_expert";
/// P* again on part of the demonstrations, to choose the trust region's scale on the rest
/// (weight_support_held_out_episodes).
inline constexpr const char* kPhaseValidationVae = "vae_validation";
inline constexpr const char* kPhaseWeights = "weights";
inline constexpr const char* kPhasePolicy = "policy";
/// DemoDICE's discriminator and value networks (algorithm demodice only), before the policy.
inline constexpr const char* kPhaseDemoDice = "demodice";

/// A progress report: phase, step of total, the latest losses and the wall times so far. Two
/// phases may report alternately (the density models train side by side), so a phase's rate
/// comes from its own phase_seconds (core/progress_reporter.h), not from the time between
/// reports.
struct Progress {
  std::string phase;
  std::int64_t step = 0;
  std::int64_t total = 0;
  Metrics losses;
  double elapsed_seconds = 0.0;  ///< since the training started
  double phase_seconds = 0.0;    ///< since this phase started
};

using ProgressCallback = std::function<void(const Progress&)>;

enum class TrainingStatus {
  kSucceeded,
  kInvalidConfig,  ///< a hyperparameter is unusable (message names it)
  kInvalidData,    ///< the dataset failed validation (message lists the errors)
  kCancelled,      ///< the cancel flag was raised
  kDiverged,       ///< a loss became NaN/Inf (message names phase and step)
};

struct PhaseMetrics {
  std::string phase;
  std::int64_t steps = 0;
  double seconds = 0.0;
  Metrics final_losses;  ///< mean of the last progress interval
};

/// One row of the loss history (every progress_interval steps).
struct LossRecord {
  std::string phase;
  std::int64_t step = 0;
  Metrics values;
};

struct TrainingResult {
  TrainingStatus status = TrainingStatus::kSucceeded;
  std::string message;
  std::vector<std::string> warnings;
  Model model;  ///< valid only when ok()
  std::vector<PhaseMetrics> phases;
  std::vector<LossRecord> history;
  bool has_weight_statistics = false;
  WeightStatistics weights;
  /// The regression weight of every sample (mean 1), stable weight modes only; else empty.
  Eigen::VectorXf sample_weights;
  bool ok() const { return status == TrainingStatus::kSucceeded; }
};

/// Trains `config.algorithm` on `dataset`. Deterministic for a given seed, data, thread count
/// and build. `progress` (optional) is called every config.progress_interval steps and at the
/// end of each phase; `cancel` (optional) is polled every step.
TrainingResult train(const Dataset& dataset, const TrainerConfig& config,
                     const ProgressCallback& progress = {},
                     const std::atomic<bool>* cancel = nullptr);

/// log P(a|s) of every sample (columns of normalised states/actions) under a VAE, with `samples`
/// importance samples, evaluated in chunks; `rng` provides the noise.
Eigen::VectorXd log_density_of(ConditionalVae<float>& vae, const Eigen::MatrixXf& states,
                               const Eigen::MatrixXf& actions, int samples, Rng& rng);

}  // namespace adr_imitation::core
