// DWBC (dwbc, core/dwbc.h): discriminator-weighted behaviour cloning. Its discriminator trains
// inside the policy phase, on the policy's current fit of each sample.
#include <algorithm>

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
    return true;
  }
};

}  // namespace

const TrainingAlgorithm& dwbc_algorithm() {
  static const Dwbc algorithm{};
  return algorithm;
}

}  // namespace adr_imitation::core::training
