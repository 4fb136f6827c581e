// The policy phase shared by every algorithm but DWBC: the (weighted) regression of the policy
// network; and TrainingAlgorithm's defaults (every sample, uniform weights).
#include <memory>

#include "adr_imitation/core/sampling.h"
#include "training_run.h"

namespace adr_imitation::core::training {

bool TrainingAlgorithm::select_policy_pool(TrainingRun& run) const {
  run.policy_pool.resize(run.dataset.size());
  for (std::int64_t i = 0; i < run.dataset.size(); ++i)
    run.policy_pool[i] = i;
  return true;
}

bool TrainingAlgorithm::train_policy(TrainingRun& run) const {
  return regress_policy(run, RegressionWeights::kUniform);
}

void initialize_policy(TrainingRun& run) {
  const TrainerConfig& config = run.config;
  run.policy = Policy<float>(
      policy_shape(run.dataset.observation_dim(), run.dataset.action_dim(), config.policy_hidden));
  Rng init(stream_seed(config.seed, 9));
  run.policy.initialize(init);
  AdamConfig adam{config.policy_learning_rate};
  adam.weight_decay = config.policy_weight_decay;
  run.policy_optimizer = Adam<float>(run.policy.parameters().size(), adam);
}

void schedule_policy_learning_rate(TrainingRun& run, std::int64_t step) {
  const TrainerConfig& config = run.config;
  if (config.policy_cosine_decay) {
    run.policy_optimizer.set_learning_rate(
        cosine_learning_rate(config.policy_learning_rate, step, config.policy_steps));
  }
}

bool regress_policy(TrainingRun& run, RegressionWeights weighting) {
  const TrainerConfig& config = run.config;
  Policy<float>& policy = run.policy;
  Adam<float>& optimizer = run.policy_optimizer;
  ConditionalVae<float>& expert = run.density.expert;
  ConditionalVae<float>& suboptimal = run.density.suboptimal;
  BatchSampler sampler(run.policy_pool, config.policy_batch_size, stream_seed(config.seed, 10));
  Rng noise_rng(stream_seed(config.seed, 11));
  const bool weighted_sampling = weighting == RegressionWeights::kSampleWeightsSampling;
  const bool in_loss = weighting == RegressionWeights::kSampleWeightsInLoss;
  const bool reference = weighting == RegressionWeights::kDensityRatioPerBatch;
  std::unique_ptr<WeightedBatchSampler> weighted_sampler;
  if (weighted_sampling) {
    weighted_sampler = std::make_unique<WeightedBatchSampler>(run.policy_pool, run.sample_weights,
                                                              config.policy_batch_size,
                                                              stream_seed(config.seed, 13));
  }
  const int samples = config.reference_weight_samples;
  const int batch_size = config.policy_batch_size;
  Eigen::MatrixXf states, actions, noise(expert.latent_dim(), batch_size * samples);
  Eigen::VectorXf weights(batch_size), expert_log_p, suboptimal_log_p;
  PhaseRunner runner = run.phase(kPhasePolicy, config.policy_steps);
  for (std::int64_t step = 1; step <= config.policy_steps; ++step) {
    const auto& batch = weighted_sampling ? weighted_sampler->next() : sampler.next();
    gather(run.states, batch, states);
    gather(run.actions, batch, actions);
    const Eigen::VectorXf* batch_weights = nullptr;
    double factor = 1.0;
    double mean_weight = 1.0;
    if (in_loss) {
      for (int k = 0; k < batch_size; ++k)
        weights(k) = run.sample_weights(batch[k]);
      batch_weights = &weights;
    } else if (reference) {
      // w = log P^(a|s) - log P*(a|s), recomputed on the batch with L samples (detached)
      noise_rng.fill_normal(noise);
      suboptimal.log_density(states, actions, noise, samples, suboptimal_log_p);
      noise_rng.fill_normal(noise);
      expert.log_density(states, actions, noise, samples, expert_log_p);
      weights = static_cast<float>(config.weight_lambda) * (suboptimal_log_p - expert_log_p);
      mean_weight = weights.mean();
      if (config.weight_mode == WeightMode::kReferenceBatchMean) {
        factor = mean_weight;
      } else {
        batch_weights = &weights;
        factor = static_cast<double>(batch_size) * run.dataset.action_dim();
      }
    }
    schedule_policy_learning_rate(run, step);
    policy.zero_gradients();
    const double loss = policy.weighted_squared_error(states, actions, batch_weights, factor, true);
    optimizer.step(policy.parameters(), policy.gradients());
    Metrics losses = {{"loss", loss}};
    if (reference)
      losses.emplace_back("batch_weight", mean_weight);
    if (!runner.record(step, losses))
      return false;
  }
  runner.finish();
  return true;
}

}  // namespace adr_imitation::core::training
