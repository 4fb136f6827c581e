// The weights phase: the frozen density models' ratio over the whole dataset, the trust region
// around the demonstrations (its scale chosen on held-out demonstrations when P*_v was
// trained), the stable modes' per-sample weights and the weight statistics.
#include <algorithm>
#include <cmath>
#include <limits>

#include "adr_imitation/core/trust_region.h"
#include "training_run.h"

namespace adr_imitation::core::training {
namespace {

// At most 2000 of `samples` (demonstration samples), evenly strided, and their groups
// (core/trust_region.h): the states the trust region is measured from.
void references_of(const TrainingRun& run, const std::vector<std::int64_t>& samples,
                   Eigen::MatrixXf* states, std::vector<std::int64_t>* groups) {
  const std::vector<std::int64_t> all_groups =
      demonstration_groups(run.episodes_of(samples), run.config.weight_support_segments);
  const std::size_t stride = std::max<std::size_t>(1, samples.size() / 2000);
  std::vector<std::int64_t> chosen;
  groups->clear();
  for (std::size_t k = 0; k < samples.size(); k += stride) {
    chosen.push_back(samples[k]);
    groups->push_back(all_groups[k]);
  }
  gather(run.states, chosen, *states);
}

// What the held-out check chose: the trust region's scale and the exponential weights'
// temperature, and the check's errors per candidate of each.
struct HeldOutChoice {
  double scale = 0.0;
  double temperature = 1.0;
  std::vector<std::pair<double, double>> scale_errors, temperature_errors;
};

// The trust region's scale and the weights' temperature that best predict the held-out
// demonstrations' actions (core/trust_region.h): for each candidate pair, the regression
// weights that the kept demonstrations' model P*_v would give every sample not held out, with
// the trust measured from the kept demonstrations, and the error of the weighted mean action of
// the 32 nearest such samples at (at most 500) held-out states. Only what is chosen varies
// (chooses_trust_scale(), chooses_temperature()); the smallest scale, then the smallest
// temperature, wins ties. The errors per candidate scale (at its best temperature) and per
// candidate temperature (at its best scale) follow (0, error) of uniform weights (plain BC).
bool choose_on_held_out(TrainingRun& run, const Eigen::VectorXd& suboptimal_log_density,
                        int samples, double spread, HeldOutChoice* choice) {
  const TrainerConfig& config = run.config;
  const std::vector<std::int64_t>& held_out = run.density.held_out_demo;
  const std::int64_t size = run.dataset.size();
  std::vector<char> held(static_cast<std::size_t>(size), 0);
  for (std::int64_t i : held_out)
    held[static_cast<std::size_t>(i)] = 1;
  std::vector<std::int64_t> candidates, queries;
  for (std::int64_t i = 0; i < size; ++i) {
    if (!held[static_cast<std::size_t>(i)])
      candidates.push_back(i);
  }
  const std::size_t stride = std::max<std::size_t>(1, held_out.size() / 500);
  for (std::size_t k = 0; k < held_out.size(); k += stride)
    queries.push_back(held_out[k]);
  Eigen::MatrixXf candidate_states, candidate_actions, query_states, query_actions;
  gather(run.states, candidates, candidate_states);
  gather(run.actions, candidates, candidate_actions);
  gather(run.states, queries, query_states);
  gather(run.actions, queries, query_actions);
  Rng rng(stream_seed(config.seed, 44));
  const Eigen::VectorXd validation_log_density = log_density_of(
      run.density.validation, candidate_states, candidate_actions, std::min(samples, 16), rng);
  Eigen::VectorXd log_ratio(static_cast<Eigen::Index>(candidates.size()));
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    log_ratio(static_cast<Eigen::Index>(k)) =
        validation_log_density(static_cast<Eigen::Index>(k)) -
        config.weight_ratio_exponent * suboptimal_log_density(candidates[k]);
  }
  if (!log_ratio.allFinite()) {
    return run.fail(TrainingStatus::kDiverged,
                    "training diverged: non-finite log density ratio of the held-out check of the "
                    "weights; no model was written");
  }
  const bool trust_region = config.weight_support_scale > 0.0;
  Eigen::VectorXd distances;
  if (trust_region) {
    Eigen::MatrixXf kept_references;
    std::vector<std::int64_t> kept_groups;  // not needed: the distances are to any kept state
    references_of(run, run.density.kept_demo, &kept_references, &kept_groups);
    distances = nearest_distances(candidate_states, kept_references);
  }
  const int neighbours_per_query = static_cast<int>(std::min<std::size_t>(32, candidates.size()));
  const Eigen::MatrixXi neighbours =
      nearest_neighbours(query_states, candidate_states, neighbours_per_query);
  const double uniform_error = weighted_neighbour_error(
      neighbours, query_actions, candidate_actions, Eigen::VectorXd::Ones(log_ratio.size()));
  const bool choose_scale = chooses_trust_scale(run), choose_temperature = chooses_temperature(run);
  const std::vector<double> scales =
      choose_scale ? trust_scale_candidates() : std::vector<double>{config.weight_support_scale};
  const std::vector<double> temperatures = choose_temperature
                                               ? weight_temperature_candidates()
                                               : std::vector<double>{config.weight_temperature};
  const double infinity = std::numeric_limits<double>::infinity();
  std::vector<double> best_per_scale(scales.size(), infinity),
      best_per_temperature(temperatures.size(), infinity);
  double best = infinity;
  for (std::size_t i = 0; i < scales.size(); ++i) {
    const Eigen::VectorXd trust = trust_region
                                      ? trust_of(distances, std::max(1e-6, scales[i] * spread))
                                      : Eigen::VectorXd::Ones(log_ratio.size());
    for (std::size_t j = 0; j < temperatures.size(); ++j) {
      const Eigen::VectorXd weights =
          regression_weights(log_ratio, config.weight_mode, config.weight_clip, temperatures[j],
                             config.weight_floor, trust, trust_region, nullptr, nullptr);
      const double error =
          weighted_neighbour_error(neighbours, query_actions, candidate_actions, weights);
      best_per_scale[i] = std::min(best_per_scale[i], error);
      best_per_temperature[j] = std::min(best_per_temperature[j], error);
      if (error < best) {
        best = error;
        choice->scale = scales[i];
        choice->temperature = temperatures[j];
      }
    }
  }
  if (choose_scale) {
    choice->scale_errors.emplace_back(0.0, uniform_error);
    for (std::size_t i = 0; i < scales.size(); ++i)
      choice->scale_errors.emplace_back(scales[i], best_per_scale[i]);
  }
  if (choose_temperature) {
    choice->temperature_errors.emplace_back(0.0, uniform_error);
    for (std::size_t j = 0; j < temperatures.size(); ++j)
      choice->temperature_errors.emplace_back(temperatures[j], best_per_temperature[j]);
  }
  return true;
}

// log Z(s) = log mean_k exp(d(s, a_k) / T) * T for K actions a_k ~ P^(.|s) per sample, with
// d = log P* - beta log P^ (beta = weight_ratio_exponent)
Eigen::VectorXd state_baseline(TrainingRun& run, double temperature, int samples, Rng& rng) {
  ConditionalVae<float>& suboptimal = run.density.suboptimal;
  const int actions_per_state = run.config.weight_baseline_actions;
  const Eigen::Index count = run.states.cols();
  const Eigen::Index expanded = count * actions_per_state;
  Eigen::MatrixXf states(run.states.rows(), expanded);
  for (Eigen::Index i = 0; i < count; ++i) {
    for (int k = 0; k < actions_per_state; ++k)
      states.col(i * actions_per_state + k) = run.states.col(i);
  }
  Eigen::MatrixXf latent(suboptimal.latent_dim(), expanded);
  rng.fill_normal(latent);
  const Eigen::MatrixXf actions = suboptimal.decode(states, latent);
  const Eigen::VectorXd ratio =
      log_density_of(run.density.expert, states, actions, samples, rng) -
      run.config.weight_ratio_exponent * log_density_of(suboptimal, states, actions, samples, rng);
  Eigen::VectorXd baseline(count);
  for (Eigen::Index i = 0; i < count; ++i) {
    const Eigen::ArrayXd scaled =
        ratio.segment(i * actions_per_state, actions_per_state).array() / temperature;
    const double top = scaled.maxCoeff();
    baseline(i) = temperature * (top + std::log((scaled - top).exp().mean()));
  }
  return baseline;
}

// The stable modes' weights of `log_ratio` (with the trust region, if on) into
// run.sample_weights, and their statistics into run.result.weights. False when training must
// stop.
bool stable_sample_weights(TrainingRun& run, const Eigen::VectorXd& log_ratio,
                           const Eigen::VectorXd& suboptimal_log_density, int samples, Rng& rng) {
  const TrainerConfig& config = run.config;
  const Dataset& dataset = run.dataset;
  TrainingResult& result = run.result;
  bool degenerate = false;
  // the trust region (if any) is also the share with which each sample counts in the
  // weights' normalisation: weights are relative to where the ratio is trusted
  const bool trust_region = config.weight_support_scale > 0.0;
  HeldOutChoice choice;
  choice.scale = config.weight_support_scale;
  choice.temperature = config.weight_temperature > 0.0 ? config.weight_temperature : 1.0;
  double bandwidth = 0.0;
  Eigen::MatrixXf references;  // the demonstration states the region is measured from
  double spread = 0.0;
  if (trust_region) {
    std::vector<std::int64_t> groups;
    references_of(run, run.demo, &references, &groups);
    spread = demonstration_spread(references, groups);
  }
  if (!run.density.held_out_demo.empty() &&
      !choose_on_held_out(run, suboptimal_log_density, samples, spread, &choice)) {
    return false;
  }
  Eigen::VectorXd centred = log_ratio;
  if (config.weight_baseline_actions > 0) {
    centred -= state_baseline(run, choice.temperature, samples, rng);
  }
  if (config.weight_demonstration_median && !run.demo.empty()) {
    std::vector<double> demo_ratios;
    for (std::int64_t i : run.demo)
      demo_ratios.push_back(centred(i));
    const std::size_t middle = demo_ratios.size() / 2;
    std::nth_element(demo_ratios.begin(), demo_ratios.begin() + middle, demo_ratios.end());
    for (std::int64_t i : run.demo)
      centred(i) = demo_ratios[middle];
  }
  if (trust_region)
    bandwidth = std::max(1e-6, choice.scale * spread);
  const Eigen::VectorXd trust = trust_region
                                    ? trust_of(nearest_distances(run.states, references), bandwidth)
                                    : Eigen::VectorXd::Ones(dataset.size());
  Eigen::VectorXd raw;
  double at_bound = 0.0;
  const Eigen::VectorXd weights =
      regression_weights(centred, config.weight_mode, config.weight_clip, choice.temperature,
                         config.weight_floor, trust, trust_region, &degenerate, &raw, &at_bound);
  if (degenerate) {
    result.warnings.push_back(
        "every density ratio log P* - log P^ is <= 0: the weights fall back to uniform "
        "(plain BC on all data)");
  }
  const double low = config.weight_mode == WeightMode::kStableClipped ? 0.0 : -1.0;
  const WeightStatistics raw_statistics =
      weight_statistics(raw, dataset.sources, low, std::numeric_limits<double>::infinity());
  // the statistics describe the weights the regression uses: the share clipped high is the
  // share at the bound weight_clip; the share clipped low is the ratio's (stable_clipped: a
  // ratio <= 0) before the floor and the trust region
  result.weights =
      weight_statistics(weights, dataset.sources, -std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::infinity());
  result.weights.fraction_clipped_low = raw_statistics.fraction_clipped_low;
  result.weights.fraction_clipped_high = at_bound;
  if (config.weight_mode == WeightMode::kStableExponential) {
    result.weights.temperature = choice.temperature;
    result.weights.temperature_errors = choice.temperature_errors;
  }
  if (trust_region) {
    result.weights.trust_scale = choice.scale;
    result.weights.trust_bandwidth = bandwidth;
    result.weights.auxiliary_trust = mean_over(trust, dataset.sources, Source::kSuboptimal);
    result.weights.held_out_errors = choice.scale_errors;
  }
  run.sample_weights = weights.cast<float>();
  result.sample_weights = run.sample_weights;
  return true;
}

}  // namespace

bool compute_weights(TrainingRun& run) {
  const TrainerConfig& config = run.config;
  TrainingResult& result = run.result;
  PhaseRunner runner = run.phase(kPhaseWeights, 1);
  int samples = is_stable(config.weight_mode) ? config.stable_weight_samples
                                              : config.reference_weight_samples;
  // the phase costs dataset size x L evaluations of both models: an optional budget bounds L
  if (is_stable(config.weight_mode) && config.weight_evaluation_budget > 0) {
    const std::int64_t affordable =
        static_cast<std::int64_t>(config.weight_evaluation_budget) / run.dataset.size();
    samples =
        static_cast<int>(std::max<std::int64_t>(std::min<std::int64_t>(samples, affordable), 8));
  }
  // both models over the whole dataset, side by side, each with its own noise stream
  Rng expert_rng(stream_seed(config.seed, 8)), suboptimal_rng(stream_seed(config.seed, 14));
  Eigen::VectorXd suboptimal_log_density, expert_log_density;
  side_by_side(
      [&] {
        suboptimal_log_density = log_density_of(run.density.suboptimal, run.states, run.actions,
                                                samples, suboptimal_rng);
      },
      [&] {
        expert_log_density =
            log_density_of(run.density.expert, run.states, run.actions, samples, expert_rng);
      });
  Rng& rng = expert_rng;  // the baseline continues the expert's stream
  const Eigen::VectorXd log_ratio =
      expert_log_density - config.weight_ratio_exponent * suboptimal_log_density;
  if (!log_ratio.allFinite()) {
    return run.fail(TrainingStatus::kDiverged,
                    "training diverged: non-finite log density ratio after the density models; "
                    "no model was written");
  }
  result.has_weight_statistics = true;
  if (is_stable(config.weight_mode)) {
    if (!stable_sample_weights(run, log_ratio, suboptimal_log_density, samples, rng))
      return false;
  } else {
    // reference modes recompute weights per batch; these statistics describe w = -log ratio
    const Eigen::VectorXd reference = -log_ratio;
    result.weights =
        weight_statistics(reference, run.dataset.sources, -std::numeric_limits<double>::infinity(),
                          std::numeric_limits<double>::infinity());
  }
  result.weights.separation_auc = separation_auc(log_ratio, run.dataset.sources);
  Metrics figures = {{"weight_mean", result.weights.mean},
                     {"separation_auc", result.weights.separation_auc},
                     {"importance_samples", static_cast<double>(samples)}};
  if (result.weights.temperature > 0.0)
    figures.emplace_back("weight_temperature", result.weights.temperature);
  if (result.weights.trust_bandwidth > 0.0) {
    figures.emplace_back("trust_scale", result.weights.trust_scale);
    figures.emplace_back("trust_bandwidth", result.weights.trust_bandwidth);
    figures.emplace_back("auxiliary_trust", result.weights.auxiliary_trust);
  }
  if (!runner.record(1, figures)) {
    return false;
  }
  runner.finish();
  return true;
}

}  // namespace adr_imitation::core::training
