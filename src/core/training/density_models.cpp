// The density-model phases: P^ (vae_suboptimal) and P* (vae_expert, with ADE for adr) side by
// side, and P*_v (vae_validation) of the trust region's held-out check.
#include <algorithm>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "adr_imitation/core/sampling.h"
#include "adr_imitation/core/trust_region.h"
#include "training_run.h"

namespace adr_imitation::core {

Eigen::VectorXd log_density_of(ConditionalVae<float>& vae, const Eigen::MatrixXf& states,
                               const Eigen::MatrixXf& actions, int samples, Rng& rng) {
  const Eigen::Index count = states.cols();
  Eigen::VectorXd result(count);
  // chunks keep the decoder batch (chunk * samples columns) near 4096
  const Eigen::Index chunk = std::max<Eigen::Index>(1, 4096 / samples);
  Eigen::MatrixXf chunk_states, chunk_actions, noise;
  Eigen::VectorXf log_p;
  for (Eigen::Index begin = 0; begin < count; begin += chunk) {
    const Eigen::Index size = std::min(chunk, count - begin);
    chunk_states = states.middleCols(begin, size);
    chunk_actions = actions.middleCols(begin, size);
    noise.resize(vae.latent_dim(), size * samples);
    rng.fill_normal(noise);
    vae.log_density(chunk_states, chunk_actions, noise, samples, log_p);
    result.segment(begin, size) = log_p.cast<double>();
  }
  return result;
}

namespace training {
namespace {

VaeConfig make_vae_config(const TrainerConfig& config, int state_dim, int action_dim) {
  VaeConfig vae;
  vae.state_dim = state_dim;
  vae.action_dim = action_dim;
  vae.latent_dim = config.vae_latent_dim;
  vae.hidden = config.vae_hidden;
  vae.beta = config.vae_beta;
  vae.max_action = 1.0;  // actions are normalised to [-1, 1]
  vae.log_std_min = config.vae_log_std_min;
  vae.log_std_max = config.vae_log_std_max;
  return vae;
}

// a number as the config file would spell it (shortest of %g)
std::string number_text(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

// One ELBO step of `vae` on `batch` (gathered into `states` / `actions`, fresh `noise` from
// `noise_rng`), and its losses
Metrics elbo_step(const TrainingRun& run, ConditionalVae<float>& vae, Adam<float>& optimizer,
                  const std::vector<std::int64_t>& batch, Rng& noise_rng, Eigen::MatrixXf& states,
                  Eigen::MatrixXf& actions, Eigen::MatrixXf& noise) {
  gather(run.states, batch, states);
  gather(run.actions, batch, actions);
  noise_rng.fill_normal(noise);
  const ElboTerms terms = vae.elbo_gradient(states, actions, noise);
  optimizer.step(vae.parameters(), vae.gradients());
  return {{"elbo", terms.loss}, {"reconstruction", terms.reconstruction}, {"kl", terms.kl}};
}

// ELBO training of P^ on D^ (streams 1-3)
bool train_suboptimal_vae(TrainingRun& run, TrainingResult& result,
                          const ProgressCallback& progress, const std::atomic<bool>* stop) {
  const TrainerConfig& config = run.config;
  ConditionalVae<float>& vae = run.density.suboptimal;
  vae = ConditionalVae<float>(
      make_vae_config(config, run.dataset.observation_dim(), run.dataset.action_dim()));
  Rng init(stream_seed(config.seed, 1));
  vae.initialize(init);
  Adam<float> optimizer(vae.parameters().size(), AdamConfig{config.vae_learning_rate});
  BatchSampler sampler(run.suboptimal, config.vae_batch_size, stream_seed(config.seed, 2));
  Rng noise_rng(stream_seed(config.seed, 3));
  Eigen::MatrixXf states, actions, noise(vae.latent_dim(), config.vae_batch_size);
  PhaseRunner runner(kPhaseSuboptimalVae, config.vae_steps, config, progress, run.cancel, result,
                     run.start, stop);
  for (std::int64_t step = 1; step <= config.vae_steps; ++step) {
    const Metrics losses =
        elbo_step(run, vae, optimizer, sampler.next(), noise_rng, states, actions, noise);
    if (!runner.record(step, losses))
      return false;
  }
  runner.finish();
  return true;
}

// ELBO on the demonstration samples `demo`, then (with `adversarial`) one ADE step pushing the
// model up on them and down on D^; random streams first_stream .. first_stream + 3
bool train_demonstration_vae(TrainingRun& run, ConditionalVae<float>& vae,
                             const std::vector<std::int64_t>& demo, bool adversarial,
                             std::uint64_t first_stream, const char* phase, TrainingResult& result,
                             const ProgressCallback& progress, const std::atomic<bool>* stop) {
  const TrainerConfig& config = run.config;
  vae = ConditionalVae<float>(
      make_vae_config(config, run.dataset.observation_dim(), run.dataset.action_dim()));
  Rng init(stream_seed(config.seed, first_stream));
  vae.initialize(init);
  Adam<float> optimizer(vae.parameters().size(), AdamConfig{config.vae_learning_rate});
  BatchSampler demo_sampler(demo, config.vae_batch_size,
                            stream_seed(config.seed, first_stream + 1));
  BatchSampler sub_sampler(run.suboptimal, config.vae_batch_size,
                           stream_seed(config.seed, first_stream + 2));
  Rng noise_rng(stream_seed(config.seed, first_stream + 3));
  const int latent = vae.latent_dim();
  const int samples = config.ade_samples;
  Eigen::MatrixXf demo_states, demo_actions, sub_states, sub_actions;
  Eigen::MatrixXf noise(latent, config.vae_batch_size);
  Eigen::MatrixXf demo_noise(latent, config.vae_batch_size * samples);
  Eigen::MatrixXf sub_noise(latent, config.vae_batch_size * samples);
  PhaseRunner runner(phase, config.vae_steps, config, progress, run.cancel, result, run.start,
                     stop);
  for (std::int64_t step = 1; step <= config.vae_steps; ++step) {
    Metrics losses = elbo_step(run, vae, optimizer, demo_sampler.next(), noise_rng, demo_states,
                               demo_actions, noise);
    if (adversarial) {
      const auto& sub_batch = sub_sampler.next();
      gather(run.states, sub_batch, sub_states);
      gather(run.actions, sub_batch, sub_actions);
      noise_rng.fill_normal(sub_noise);
      noise_rng.fill_normal(demo_noise);
      vae.zero_gradients();
      const double ade = vae.ade(sub_states, sub_actions, sub_noise, demo_states, demo_actions,
                                 demo_noise, samples, config.adversarial_weight, true);
      optimizer.step(vae.parameters(), vae.gradients());
      losses.emplace_back("ade", ade);
    }
    if (!runner.record(step, losses))
      return false;
  }
  runner.finish();
  return true;
}

}  // namespace

bool chooses_trust_scale(const TrainingRun& run) {
  const TrainerConfig& config = run.config;
  if (!is_stable(config.weight_mode) || !(config.weight_support_scale > 0.0))
    return false;
  const std::vector<std::int64_t> episodes = run.episodes_of(run.demo);
  const std::set<std::int64_t> distinct(episodes.begin(), episodes.end());
  return static_cast<std::int64_t>(distinct.size()) <= config.weight_support_held_out_episodes;
}

bool chooses_temperature(const TrainingRun& run) {
  return run.config.weight_mode == WeightMode::kStableExponential &&
         run.config.weight_temperature == 0.0;
}

// The two models are independent (the expert model's ADE term reads suboptimal data, not the
// suboptimal model), so with two or more threads they train at the same time, one per thread,
// each with serial products: a whole model per core loses nothing to splitting small products,
// keeps working when the other core is busy, and gives the same models for every thread count.
bool train_density_models(TrainingRun& run, bool adversarial) {
  std::mutex progress_mutex;
  const ProgressCallback serialized = [&](const Progress& report) {
    std::lock_guard<std::mutex> lock(progress_mutex);
    if (run.progress)
      run.progress(report);
  };
  TrainingResult suboptimal_result, expert_result;
  std::atomic<bool> stop{false};
  bool suboptimal_ok = false, expert_ok = false;
  side_by_side(
      [&] {
        suboptimal_ok = train_suboptimal_vae(run, suboptimal_result, serialized, &stop);
        if (!suboptimal_ok)
          stop.store(true);
      },
      [&] {
        expert_ok = train_demonstration_vae(run, run.density.expert, run.demo, adversarial, 4,
                                            kPhaseExpertVae, expert_result, serialized, &stop);
        if (!expert_ok)
          stop.store(true);
      });
  TrainingResult& result = run.result;
  for (TrainingResult* part : {&suboptimal_result, &expert_result}) {
    result.phases.insert(result.phases.end(), part->phases.begin(), part->phases.end());
    result.history.insert(result.history.end(), part->history.begin(), part->history.end());
  }
  if (suboptimal_ok && expert_ok)
    return true;
  // the phase that failed first names the cause; the other was only stopped
  const TrainingResult& failed =
      !suboptimal_ok && !suboptimal_result.message.empty() ? suboptimal_result : expert_result;
  return run.fail(failed.status, failed.message);
}

// P* again, on the kept demonstration groups only, so that its ratio at the held-out states is
// an extrapolation, as it is at every state no demonstration visits
bool train_validation_vae(TrainingRun& run, bool adversarial) {
  if (!chooses_trust_scale(run) && !chooses_temperature(run))
    return true;
  DensityModels& density = run.density;
  const std::vector<std::int64_t> groups =
      demonstration_groups(run.episodes_of(run.demo), run.config.weight_support_segments);
  // groups ranked by first appearance; the odd ones are held out
  std::map<std::int64_t, std::size_t> rank;
  for (std::int64_t group : groups)
    rank.emplace(group, rank.size());
  for (std::size_t k = 0; k < run.demo.size(); ++k)
    (rank[groups[k]] % 2 == 1 ? density.held_out_demo : density.kept_demo).push_back(run.demo[k]);
  constexpr std::size_t kMinimum = 8;
  if (density.held_out_demo.size() < kMinimum || density.kept_demo.size() < kMinimum) {
    const bool scale = chooses_trust_scale(run), temperature = chooses_temperature(run);
    const std::string what = scale && temperature ? "the trust region's scale and the weights' "
                                                    "temperature were"
                             : scale              ? "the trust region's scale was"
                                                  : "the weights' temperature was";
    const std::string used =
        scale && temperature
            ? "weight_support_scale " + number_text(run.config.weight_support_scale) +
                  " and temperature 1 are used"
        : scale
            ? "weight_support_scale " + number_text(run.config.weight_support_scale) + " is used"
            : "temperature 1 is used";
    run.result.warnings.push_back(what + " not chosen on held-out demonstrations (" +
                                  std::to_string(density.held_out_demo.size()) + " held out, " +
                                  std::to_string(density.kept_demo.size()) +
                                  " kept; 8 of each needed): " + used);
    density.held_out_demo.clear();
    density.kept_demo.clear();
    return true;
  }
  return train_demonstration_vae(run, density.validation, density.kept_demo, adversarial, 40,
                                 kPhaseValidationVae, run.result, run.progress, nullptr);
}

}  // namespace training
}  // namespace adr_imitation::core
