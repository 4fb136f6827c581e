// The model's assembly from a finished run: networks, configuration, data summary, metrics and
// the OOD monitor's calibration. No wall times go in: the file must be reproducible byte for
// byte.
#include "adr_imitation/core/statistics.h"
#include "training_run.h"

namespace adr_imitation::core::training {

void assemble_model(TrainingRun& run, bool density_models) {
  const TrainingResult& result = run.result;
  Model& model = run.result.model;
  model.observation_dim = run.dataset.observation_dim();
  model.action_dim = run.dataset.action_dim();
  model.normalizer = run.normalizer;
  model.policy_shape = run.policy.shape();
  model.policy_parameters = run.policy.parameters();
  model.has_density_models = density_models;
  if (model.has_density_models) {
    model.expert_vae_config = run.density.expert.config();
    model.expert_vae_parameters = run.density.expert.parameters();
    model.suboptimal_vae_config = run.density.suboptimal.config();
    model.suboptimal_vae_parameters = run.density.suboptimal.parameters();
  }
  model.training_config = run.config.to_key_values();
  model.dataset_summary = summarize(run.dataset);
  // metrics: final losses and weight statistics
  for (const PhaseMetrics& phase : result.phases) {
    for (const auto& [name, value] : phase.final_losses) {
      model.metrics.emplace_back(phase.phase + "/" + name, value);
    }
  }
  if (result.has_weight_statistics) {
    const WeightStatistics& w = result.weights;
    // the weights phase's final figures already hold some of them (separation_auc)
    add_new_metrics(model.metrics, {{"weights/mean", w.mean},
                                    {"weights/std", w.std},
                                    {"weights/min", w.min},
                                    {"weights/max", w.max},
                                    {"weights/fraction_clipped_low", w.fraction_clipped_low},
                                    {"weights/fraction_clipped_high", w.fraction_clipped_high},
                                    {"weights/demonstration_mean", w.demonstration_mean},
                                    {"weights/suboptimal_mean", w.suboptimal_mean},
                                    {"weights/separation_auc", w.separation_auc}});
  }
  if (model.has_density_models) {
    // calibration of the out-of-distribution monitor, on the quantity it watches:
    // log P*(pi(s)|s) of the final policy at the demonstration states (16 IS samples)
    Eigen::MatrixXf demo_states;
    gather(run.states, run.demo, demo_states);
    const Eigen::MatrixXf demo_policy_actions = run.policy.forward(demo_states);
    Rng rng(stream_seed(run.config.seed, 12));
    const Eigen::VectorXd demo_density =
        log_density_of(run.density.expert, demo_states, demo_policy_actions, 16, rng);
    for (double q : {0.01, 0.05, 0.5}) {
      model.metrics.emplace_back(
          "expert_log_density/policy_on_demo_q" + std::to_string(int(q * 100)),
          quantile(demo_density, q));
    }
  }
}

}  // namespace adr_imitation::core::training
