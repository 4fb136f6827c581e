// DWBC (dwbc, core/dwbc.h): discriminator-weighted behaviour cloning. Its discriminator trains
// inside the policy phase, on the policy's current fit of each sample; after it, the weight the
// final discriminator gives every sample is reported like ADR's and DemoDICE's.
#include <algorithm>
#include <limits>

#include "adr_imitation/core/dwbc.h"
#include "adr_imitation/core/sampling.h"
#include "training_run.h"

namespace adr_imitation::core::training {
namespace {

class Dwbc : public TrainingAlgorithm {
 public:
  // Per step a demonstration batch and a dataset batch; the discriminator sees the policy's
  // current fit of each sample, takes one step, and its logits weight the policy's regression
  // of both batches (same network, optimiser and schedule as the others).
  bool train_policy(TrainingRun& run) const override {
    const TrainerConfig& config = run.config;
    Policy<float>& policy = run.policy;
    Adam<float>& optimizer = run.policy_optimizer;
    const int batch_size = config.policy_batch_size;
    const int state_dim = run.dataset.observation_dim(), action_dim = run.dataset.action_dim();
    BatchSampler demo_sampler(run.demo, batch_size, stream_seed(config.seed, 20));
    BatchSampler all_sampler(run.policy_pool, batch_size, stream_seed(config.seed, 21));
    Rng init(stream_seed(config.seed, 22));
    DwbcDiscriminator discriminator(state_dim, action_dim, config.dwbc_hidden,
                                    config.dwbc_learning_rate, init);
    const std::int64_t both = 2 * static_cast<std::int64_t>(batch_size);
    std::vector<std::int64_t> batch(both);
    Eigen::MatrixXf states, actions, inputs(state_dim + action_dim + 1, both);
    Eigen::VectorXf demo_logits, all_logits, demo_weights, all_weights, weights(both);
    PhaseRunner runner = run.phase(kPhasePolicy, config.policy_steps);
    for (std::int64_t step = 1; step <= config.policy_steps; ++step) {
      const auto& demo_batch = demo_sampler.next();
      std::copy(demo_batch.begin(), demo_batch.end(), batch.begin());
      const auto& all_batch = all_sampler.next();
      std::copy(all_batch.begin(), all_batch.end(), batch.begin() + batch_size);
      gather(run.states, batch, states);
      gather(run.actions, batch, actions);
      // the discriminator's inputs: (s, a, the policy's fit of a at s)
      const Eigen::MatrixXf& predicted = policy.forward(states);
      inputs.topRows(state_dim) = states;
      inputs.middleRows(state_dim, action_dim) = actions;
      for (Eigen::Index k = 0; k < both; ++k) {
        const float error = (predicted.col(k) - actions.col(k)).squaredNorm() / action_dim;
        inputs(state_dim + action_dim, k) = dwbc_fit_feature(error);
      }
      const double risk =
          discriminator.step(inputs, batch_size, config.dwbc_eta, &demo_logits, &all_logits);
      dwbc_policy_weights(demo_logits, all_logits, config.dwbc_alpha, config.dwbc_eta,
                          &demo_weights, &all_weights);
      weights << demo_weights, all_weights;
      schedule_policy_learning_rate(run, step);
      // mean over each batch of its weighted error (the factor 2 undoes the mean over both), on
      // the forward pass the discriminator's inputs came from
      policy.zero_gradients();
      const double loss = policy.weighted_squared_error_of_forward(actions, &weights, 2.0, true);
      optimizer.step(policy.parameters(), policy.gradients());
      const Metrics losses = {{"loss", loss},
                              {"discriminator_risk", risk},
                              {"demo_weight", demo_weights.mean()},
                              {"dataset_weight", all_weights.mean()}};
      if (!runner.record(step, losses))
        return false;
    }
    runner.finish();
    return report_weights(run, discriminator);
  }

 private:
  // The weight the final discriminator gives every sample in the policy's loss
  // (dwbc_sample_weights()), and its statistics; the policy is not changed. The separation AUC
  // is that of the discriminator's logits.
  static bool report_weights(TrainingRun& run, DwbcDiscriminator& discriminator) {
    const Dataset& dataset = run.dataset;
    const int state_dim = dataset.observation_dim(), action_dim = dataset.action_dim();
    const Eigen::Index samples = dataset.size(), chunk = 4096;
    Eigen::VectorXf logits(samples);
    Eigen::MatrixXf states, actions, inputs;
    for (Eigen::Index start = 0; start < samples; start += chunk) {
      const Eigen::Index size = std::min(chunk, samples - start);
      states = run.states.middleCols(start, size);
      actions = run.actions.middleCols(start, size);
      const Eigen::MatrixXf& predicted = run.policy.forward(states);
      inputs.resize(state_dim + action_dim + 1, size);
      inputs.topRows(state_dim) = states;
      inputs.middleRows(state_dim, action_dim) = actions;
      for (Eigen::Index k = 0; k < size; ++k) {
        const float error = (predicted.col(k) - actions.col(k)).squaredNorm() / action_dim;
        inputs(state_dim + action_dim, k) = dwbc_fit_feature(error);
      }
      logits.segment(start, size) = discriminator.network().evaluate(inputs).cast<float>();
    }
    const Eigen::VectorXd weights =
        dwbc_sample_weights(logits, dataset.sources, run.config.dwbc_alpha, run.config.dwbc_eta);
    if (!logits.allFinite() || !weights.allFinite()) {
      return run.fail(TrainingStatus::kDiverged,
                      "training diverged: non-finite DWBC weights; no model was written");
    }
    TrainingResult& result = run.result;
    result.has_weight_statistics = true;
    result.weights =
        weight_statistics(weights, dataset.sources, -std::numeric_limits<double>::infinity(),
                          std::numeric_limits<double>::infinity());
    result.weights.separation_auc = separation_auc(logits.cast<double>(), dataset.sources);
    run.sample_weights = weights.cast<float>();
    result.sample_weights = run.sample_weights;
    return true;
  }
};

}  // namespace

const TrainingAlgorithm& dwbc_algorithm() {
  static const Dwbc algorithm{};
  return algorithm;
}

}  // namespace adr_imitation::core::training
