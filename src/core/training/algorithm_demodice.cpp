// DemoDICE (demodice, core/demodice.h): its discriminator and value networks (phase demodice)
// give every sample a weight, which then weights the policy's regression.
#include <limits>

#include "adr_imitation/core/demodice.h"
#include "adr_imitation/core/sampling.h"
#include "adr_imitation/core/scalar_network.h"
#include "training_run.h"

namespace adr_imitation::core::training {
namespace {

class DemoDice : public TrainingAlgorithm {
 public:
  // Per step one discriminator step on a demonstration batch and a dataset batch, then one
  // value step on a batch of transitions and of initial states, with the rewards of the
  // discriminator before its step; then the weights of every sample.
  bool train_weights(TrainingRun& run) const override {
    const TrainerConfig& config = run.config;
    const Dataset& dataset = run.dataset;
    const int batch_size = config.policy_batch_size;
    const int state_dim = dataset.observation_dim(), action_dim = dataset.action_dim();
    const Transitions transitions = transitions_of(dataset.episode_ids);
    Rng init(stream_seed(config.seed, 30));
    ScalarNetwork discriminator(state_dim + action_dim, config.demodice_hidden,
                                config.demodice_learning_rate, init);
    ScalarNetwork value(state_dim, config.demodice_hidden, config.demodice_learning_rate, init);
    BatchSampler demo_sampler(run.demo, batch_size, stream_seed(config.seed, 31));
    BatchSampler all_sampler(run.policy_pool, batch_size, stream_seed(config.seed, 32));
    BatchSampler initial_sampler(transitions.initial, batch_size, stream_seed(config.seed, 33));
    Rng penalty_rng(stream_seed(config.seed, 34));
    const Eigen::Index batch = batch_size;
    Eigen::MatrixXf pairs(state_dim + action_dim, 2 * batch), value_inputs(state_dim, 3 * batch);
    Eigen::MatrixXf interpolates(state_dim + action_dim, 2 * batch);
    Eigen::VectorXf logits, expert_gradient, union_gradient, logit_gradient(2 * batch);
    Eigen::VectorXf rewards(batch), values, initial_gradient, value_gradient, next_gradient;
    Eigen::VectorXf output_gradient(3 * batch);
    const double gamma = config.demodice_gamma, alpha = config.demodice_alpha;
    PhaseRunner runner = run.phase(kPhaseDemoDice, config.demodice_steps);
    for (std::int64_t step = 1; step <= config.demodice_steps; ++step) {
      const auto& demo_batch = demo_sampler.next();
      const auto& all_batch = all_sampler.next();
      for (Eigen::Index k = 0; k < batch; ++k) {
        pairs.col(k) << run.states.col(demo_batch[k]), run.actions.col(demo_batch[k]);
        pairs.col(batch + k) << run.states.col(all_batch[k]), run.actions.col(all_batch[k]);
      }
      logits = discriminator.forward(pairs).row(0).transpose();
      const double discriminator_loss = demodice_discriminator_loss(
          logits.head(batch), logits.tail(batch), &expert_gradient, &union_gradient);
      logit_gradient << expert_gradient, union_gradient;
      discriminator.backward(logit_gradient);
      if (config.demodice_gradient_penalty > 0.0) {
        // at points between a demonstration and a dataset sample, and between two dataset
        // samples (the paper's interpolates)
        for (Eigen::Index k = 0; k < batch; ++k) {
          const float share = static_cast<float>(penalty_rng.uniform());
          const Eigen::Index other = batch + static_cast<Eigen::Index>(penalty_rng.index(batch));
          interpolates.col(k) = share * pairs.col(k) + (1.0f - share) * pairs.col(batch + k);
          interpolates.col(batch + k) =
              share * pairs.col(other) + (1.0f - share) * pairs.col(batch + k);
        }
        discriminator.add_gradient_penalty(interpolates, config.demodice_gradient_penalty);
      }
      discriminator.step();
      // the value step on the same dataset batch: r = z, clipped
      rewards = logits.tail(batch).cwiseMax(-kDemoDiceMaxReward).cwiseMin(kDemoDiceMaxReward);
      const auto& initial_batch = initial_sampler.next();
      for (Eigen::Index k = 0; k < batch; ++k) {
        value_inputs.col(k) = run.states.col(initial_batch[k]);
        value_inputs.col(batch + k) = run.states.col(all_batch[k]);
        value_inputs.col(2 * batch + k) = run.states.col(transitions.next[all_batch[k]]);
      }
      values = value.forward(value_inputs).row(0).transpose();
      const double value_loss = demodice_value_loss(
          values.head(batch), values.segment(batch, batch), values.tail(batch), rewards, gamma,
          alpha, &initial_gradient, &value_gradient, &next_gradient);
      output_gradient << initial_gradient, value_gradient, next_gradient;
      value.backward(output_gradient);
      value.step();
      if (!runner.record(step,
                         {{"discriminator_loss", discriminator_loss}, {"value_loss", value_loss}}))
        return false;
    }
    // the weights of every sample from the final networks
    Eigen::MatrixXf all_pairs(state_dim + action_dim, dataset.size());
    all_pairs << run.states, run.actions;
    const Eigen::VectorXd reward = discriminator.evaluate(all_pairs)
                                       .cwiseMax(-kDemoDiceMaxReward)
                                       .cwiseMin(kDemoDiceMaxReward);
    const Eigen::VectorXd state_value = value.evaluate(run.states);
    Eigen::VectorXd advantage(dataset.size());
    for (std::int64_t i = 0; i < dataset.size(); ++i)
      advantage(i) = reward(i) + gamma * state_value(transitions.next[i]) - state_value(i);
    const Eigen::VectorXd weights = demodice_weights(advantage, alpha);
    if (!weights.allFinite()) {
      return run.fail(TrainingStatus::kDiverged,
                      "training diverged: non-finite DemoDICE weights; no model was written");
    }
    TrainingResult& result = run.result;
    result.has_weight_statistics = true;
    result.weights =
        weight_statistics(weights, dataset.sources, -std::numeric_limits<double>::infinity(),
                          std::numeric_limits<double>::infinity());
    result.weights.separation_auc = separation_auc(advantage, dataset.sources);
    run.sample_weights = weights.cast<float>();
    result.sample_weights = run.sample_weights;
    runner.finish();
    return true;
  }

  // uniform batches with the weights in the loss, as the paper does (never weighted sampling)
  bool train_policy(TrainingRun& run) const override {
    return regress_policy(run, RegressionWeights::kSampleWeightsInLoss);
  }
};

}  // namespace

const TrainingAlgorithm& demodice_algorithm() {
  static const DemoDice algorithm{};
  return algorithm;
}

}  // namespace adr_imitation::core::training
