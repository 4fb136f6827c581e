// What the phases of one training share (private to src/core): the run's state, the phase
// bookkeeping, the phases every algorithm draws on, and TrainingAlgorithm, the one interface
// the algorithms implement. An algorithm is one file algorithm_<family>.cpp beside this one
// plus one line in the registry include/adr_imitation/core/trainer_algorithms.h.
//
// core::train() (src/core/trainer.cpp) runs, in this order: the preparation (validation, the
// policy's samples, threads, normalisation), TrainingAlgorithm::train_weights(),
// initialize_policy(), TrainingAlgorithm::train_policy() and assemble_model().
//
// Determinism: every random number comes from a stream of its own, stream_seed(seed, purpose),
// with a purpose number fixed per use; a phase must not draw from another phase's stream.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "adr_imitation/core/adam.h"
#include "adr_imitation/core/dataset.h"
#include "adr_imitation/core/policy.h"
#include "adr_imitation/core/thread_pool.h"
#include "adr_imitation/core/threading.h"
#include "adr_imitation/core/trainer.h"
#include "adr_imitation/core/trainer_config.h"
#include "adr_imitation/core/vae.h"

namespace adr_imitation::core::training {

using Clock = std::chrono::steady_clock;

/// The seed of random stream `purpose` of a training with seed `seed`: distinct, reproducible
/// streams per purpose, all derived from the one seed. The purposes in use: 1-3 vae_suboptimal,
/// 4-7 vae_expert, 8 and 14 the weights, 9 the policy's initialisation, 10, 11 and 13 its
/// batches, 12 the OOD calibration, 20-22 DWBC, 30-34 DemoDICE, 40-43 vae_validation, 44 the
/// trust region's check.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t purpose);

/// Copies the columns `indices` of `source` into `out` (resized to indices.size() columns).
void gather(const Eigen::MatrixXf& source, const std::vector<std::int64_t>& indices,
            Eigen::MatrixXf& out);

/// Runs `first` on a thread of its own and `second` on the calling one, each with serial
/// products, when the product pool has two or more threads; one after the other otherwise.
/// Each must draw from its own random streams, so that the results do not depend on the
/// thread count.
template <typename First, typename Second>
void side_by_side(First&& first, Second&& second) {
  const int threads = product_pool().threads();
  if (threads < 2) {
    first();
    second();
    return;
  }
  resize_product_pool(1);
  std::thread thread([&] {
    flush_denormals_in_this_thread();
    first();
  });
  second();
  thread.join();
  resize_product_pool(threads);
}

/// The bookkeeping of one phase: progress reports every config.progress_interval steps and at
/// the last, the loss history, the phase's record, cancellation and divergence. References
/// the objects it is given; they must outlive it.
class PhaseRunner {
 public:
  /// Phase `phase` of `total` steps, reporting to `progress` (may be empty) and recording into
  /// `result`; `cancel` (may be null) is the user's flag, `stop` (may be null) is raised when a
  /// phase running beside this one failed; `start` is the training's start (elapsed times).
  PhaseRunner(const char* phase, std::int64_t total, const TrainerConfig& config,
              const ProgressCallback& progress, const std::atomic<bool>* cancel,
              TrainingResult& result, Clock::time_point start,
              const std::atomic<bool>* stop = nullptr);

  /// Records step `step` (1..total) with its `losses`. False when training must stop: a loss
  /// is NaN/Inf (kDiverged), cancel is raised (kCancelled) or stop is raised (kCancelled with
  /// an empty message: the other phase's result says why); result's status says which.
  bool record(std::int64_t step, const Metrics& losses);
  /// Appends the phase's PhaseMetrics (steps, wall time, last interval's mean losses) to the
  /// result.
  void finish();

 private:
  void flush(std::int64_t step);

  const char* phase_;
  std::int64_t total_;
  const TrainerConfig& config_;
  const ProgressCallback& progress_;
  const std::atomic<bool>* cancel_;
  TrainingResult& result_;
  Clock::time_point start_;
  const std::atomic<bool>* stop_;
  Clock::time_point phase_start_;
  std::vector<double> sums_;
  std::int64_t count_ = 0;
  Metrics names_;
  Metrics last_means_;
};

/// ADR's density models (normalised states and actions), and the split of the demonstrations
/// that chooses the trust region's scale; default-constructed for the other algorithms.
struct DensityModels {
  ConditionalVae<float> suboptimal;  ///< P^, on the suboptimal samples
  ConditionalVae<float> expert;      ///< P*, on the demonstrations
  /// P* of the kept demonstrations only (vae_validation; trained when the scale is chosen on
  /// held-out demonstrations, else untouched)
  ConditionalVae<float> validation;
  /// The demonstration samples P*_v was and was not trained on; both empty when the scale is
  /// not chosen on held-out demonstrations.
  std::vector<std::int64_t> kept_demo, held_out_demo;
};

/// The state of one training, shared by its phases; each phase reads what the earlier ones
/// left. Holds references to the caller's dataset, config, callback and flag, which must
/// outlive it.
struct TrainingRun {
  TrainingRun(const Dataset& dataset, const TrainerConfig& config, const ProgressCallback& progress,
              const std::atomic<bool>* cancel);

  /// Sets the result's status and message; returns false, for `return run.fail(...)`.
  bool fail(TrainingStatus status, std::string message);
  /// A PhaseRunner of phase `name` (`total` steps) reporting to this run's callback and
  /// result.
  PhaseRunner phase(const char* name, std::int64_t total);
  /// The episode id of each of `samples` (dataset indices), in their order.
  std::vector<std::int64_t> episodes_of(const std::vector<std::int64_t>& samples) const;

  const Dataset& dataset;
  const TrainerConfig& config;
  const ProgressCallback& progress;  ///< may be empty
  const std::atomic<bool>* cancel;   ///< may be null
  Clock::time_point start;           ///< the training's start
  TrainingResult result;             ///< what train() returns

  // the preparation's
  std::vector<std::int64_t> demo, suboptimal;  ///< dataset indices of each source, ascending
  std::vector<std::int64_t> policy_pool;       ///< the samples the policy regresses on
  Normalizer normalizer;
  Eigen::MatrixXf states, actions;  ///< normalised, one column per sample of the dataset

  DensityModels density;
  /// Per-sample regression weights (one per dataset sample, mean 1) of the algorithms that
  /// compute them before the policy (ADR's stable modes, DemoDICE); else empty.
  Eigen::VectorXf sample_weights;
  Policy<float> policy;          ///< initialised by initialize_policy()
  Adam<float> policy_optimizer;  ///< initialised by initialize_policy()
};

/// What differs between the algorithms; every other step of a training is shared. The
/// implementations are stateless; the registry holds one instance of each.
class TrainingAlgorithm {
 public:
  virtual ~TrainingAlgorithm() = default;

  /// True when the algorithm fits the two density models (run.density.suboptimal and
  /// .expert): the dataset must then hold suboptimal samples, vae_steps must be > 0, and the
  /// model file carries the models and the OOD monitor's calibration. Default false.
  virtual bool needs_density_models() const { return false; }

  /// Fills run.policy_pool with the dataset indices (ascending) the policy regresses on.
  /// Default: every sample. False with run.result's status and message set when the dataset
  /// cannot provide them.
  virtual bool select_policy_pool(TrainingRun& run) const;

  /// The phases between the preparation and the policy, which give the policy's regression
  /// its weights (ADR's density models and weights phase, DemoDICE's networks). Default:
  /// none. False when training must stop (run.result says why).
  virtual bool train_weights(TrainingRun& run) const { return true; }

  /// The policy phase (kPhasePolicy), on run.policy and run.policy_optimizer as
  /// initialize_policy() left them. Default: regress_policy() with uniform weights. False
  /// when training must stop (run.result says why).
  virtual bool train_policy(TrainingRun& run) const;
};

/// The registered algorithm `algorithm` (core/trainer_algorithms.h); null for a value outside
/// the registry.
const TrainingAlgorithm* find_training_algorithm(Algorithm algorithm);

/// The registry's instances, one per line of core/trainer_algorithms.h, each defined in its
/// algorithm's file (adr_algorithm() in algorithm_adr.cpp, ...). Static; never null.
#define ADR_TRAINER_ALGORITHM(enumerator, name, instance) const TrainingAlgorithm& instance();
#include "adr_imitation/core/trainer_algorithms.h"
#undef ADR_TRAINER_ALGORITHM

// --- the shared phases -------------------------------------------------------------------

/// vae_suboptimal (P^ by its ELBO on the suboptimal samples) and vae_expert (P* by its ELBO on
/// the demonstrations, and with `adversarial` one ADE step per step against the suboptimal
/// samples, weight config.adversarial_weight) side by side (side_by_side()), into
/// run.density. Reports and phase records are merged in phase order. False when training must
/// stop (the phase that failed first names the cause).
bool train_density_models(TrainingRun& run, bool adversarial);

/// Whether the trust region's scale is chosen on held-out demonstrations: stable weight modes,
/// weight_support_scale > 0, at most weight_support_held_out_episodes demonstration episodes.
bool chooses_trust_scale(const TrainingRun& run);

/// Whether the exponential weights' temperature is chosen on held-out demonstrations
/// (stable_exponential with weight_temperature 0, any number of demonstration episodes).
bool chooses_temperature(const TrainingRun& run);

/// vae_validation when the trust region's scale or the weights' temperature is chosen on
/// held-out demonstrations (chooses_trust_scale(), chooses_temperature()): splits the
/// demonstrations' groups into kept and held-out, and trains P*_v on the kept ones as
/// train_density_models() trains P* (`adversarial` alike). With fewer than 8 samples on either side
/// it warns and leaves both lists empty. False when training must stop.
bool train_validation_vae(TrainingRun& run, bool adversarial);

/// The weights phase (kPhaseWeights): both density models' log densities over every sample,
/// their ratio, the trust region and, in the stable modes, run.sample_weights; the weight
/// statistics into run.result. False when training must stop (a non-finite ratio diverges).
bool compute_weights(TrainingRun& run);

/// A fresh policy network (config.policy_hidden, stream 9) in run.policy and its Adam
/// (policy_learning_rate, policy_weight_decay) in run.policy_optimizer.
void initialize_policy(TrainingRun& run);

/// How regress_policy() weights the policy's regression.
enum class RegressionWeights {
  kUniform,  ///< plain BC on uniform batches of run.policy_pool
  /// uniform batches, each sample's error weighted by run.sample_weights (DemoDICE, and ADR's
  /// stable modes without weighted_sampling)
  kSampleWeightsInLoss,
  /// batches drawn in proportion to run.sample_weights, regressed unweighted (ADR's stable
  /// modes with weighted_sampling)
  kSampleWeightsSampling,
  /// w = weight_lambda (log P^ - log P*) recomputed on every batch from run.density with
  /// reference_weight_samples importance samples; its batch mean scales the loss
  /// (kReferenceBatchMean) or each sample's error (kReferencePerSample) (ADR's reference modes)
  kDensityRatioPerBatch,
};

/// The policy phase of every algorithm but DWBC: policy_steps Adam steps of the (weighted)
/// squared error on batches of policy_batch_size from run.policy_pool. False when training
/// must stop.
bool regress_policy(TrainingRun& run, RegressionWeights weighting);

/// Sets the policy optimiser's learning rate for step `step` (1..policy_steps) when
/// policy_cosine_decay is on; leaves it otherwise.
void schedule_policy_learning_rate(TrainingRun& run, std::int64_t step);

/// Fills run.result.model: normaliser, policy, the density models when `density_models`,
/// configuration, dataset summary, final losses, weight statistics and (with density models)
/// the OOD monitor's calibration, log P*(pi(s)|s) quantiles at the demonstration states.
void assemble_model(TrainingRun& run, bool density_models);

}  // namespace adr_imitation::core::training
