#include "adr_imitation/core/trainer.h"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "adr_imitation/core/adam.h"
#include "adr_imitation/core/demodice.h"
#include "adr_imitation/core/dwbc.h"
#include "adr_imitation/core/policy.h"
#include "adr_imitation/core/sampling.h"
#include "adr_imitation/core/statistics.h"
#include "adr_imitation/core/thread_pool.h"
#include "adr_imitation/core/threading.h"
#include "adr_imitation/core/trust_region.h"
#include "adr_imitation/core/vae.h"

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

namespace {

using Clock = std::chrono::steady_clock;

// Distinct, reproducible streams per purpose, all derived from the one seed.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t purpose) {
  return seed * 0x9E3779B97F4A7C15ULL + purpose * 0xD1B54A32D192ED03ULL + 1;
}

// Runs the bookkeeping of one phase: progress reports, history, cancellation, divergence.
class PhaseRunner {
 public:
  PhaseRunner(const char* phase, std::int64_t total, const TrainerConfig& config,
              const ProgressCallback& progress, const std::atomic<bool>* cancel,
              TrainingResult& result, Clock::time_point start,
              const std::atomic<bool>* stop = nullptr)
      : phase_(phase),
        total_(total),
        config_(config),
        progress_(progress),
        cancel_(cancel),
        result_(result),
        start_(start),
        stop_(stop),
        phase_start_(Clock::now()) {}

  // false when training must stop (result_.status says why)
  bool record(std::int64_t step, const Metrics& losses) {
    for (const auto& [name, value] : losses) {
      if (!std::isfinite(value)) {
        std::ostringstream message;
        message << "training diverged: " << name << " is " << value << " in phase " << phase_
                << " at step " << step << "; no model was written";
        result_.status = TrainingStatus::kDiverged;
        result_.message = message.str();
        return false;
      }
    }
    if (sums_.empty())
      sums_.assign(losses.size(), 0.0);
    for (std::size_t i = 0; i < losses.size(); ++i)
      sums_[i] += losses[i].second;
    ++count_;
    names_ = losses;
    if (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed)) {
      result_.status = TrainingStatus::kCancelled;
      result_.message = std::string("training cancelled in phase ") + phase_ + " at step " +
                        std::to_string(step) + "; no model was written";
      return false;
    }
    if (stop_ != nullptr && stop_->load(std::memory_order_relaxed)) {
      // a phase running beside this one failed; its result says why
      result_.status = TrainingStatus::kCancelled;
      result_.message.clear();
      return false;
    }
    if (step % config_.progress_interval == 0 || step == total_)
      flush(step);
    return true;
  }

  void finish() {
    PhaseMetrics metrics;
    metrics.phase = phase_;
    metrics.steps = total_;
    metrics.seconds = std::chrono::duration<double>(Clock::now() - phase_start_).count();
    metrics.final_losses = last_means_;
    result_.phases.push_back(metrics);
  }

 private:
  void flush(std::int64_t step) {
    Metrics means = names_;
    for (std::size_t i = 0; i < means.size(); ++i)
      means[i].second = sums_[i] / count_;
    std::fill(sums_.begin(), sums_.end(), 0.0);
    count_ = 0;
    last_means_ = means;
    result_.history.push_back({phase_, step, means});
    if (progress_) {
      const Clock::time_point now = Clock::now();
      progress_({phase_, step, total_, means, std::chrono::duration<double>(now - start_).count(),
                 std::chrono::duration<double>(now - phase_start_).count()});
    }
  }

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

void gather(const Eigen::MatrixXf& source, const std::vector<std::int64_t>& indices,
            Eigen::MatrixXf& out) {
  out.resize(source.rows(), static_cast<Eigen::Index>(indices.size()));
  for (std::size_t k = 0; k < indices.size(); ++k)
    out.col(k) = source.col(indices[k]);
}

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

class Pipeline {
 public:
  Pipeline(const Dataset& dataset, const TrainerConfig& config, const ProgressCallback& progress,
           const std::atomic<bool>* cancel)
      : dataset_(dataset), config_(config), progress_(progress), cancel_(cancel) {}

  TrainingResult run() {
    start_ = Clock::now();
    if (!prepare())
      return std::move(result_);
    if (uses_density_models(config_.algorithm)) {
      if (!train_density_models() || !train_validation_vae() || !compute_weights()) {
        return std::move(result_);
      }
    }
    if (config_.algorithm == Algorithm::kDemoDice && !train_demodice())
      return std::move(result_);
    if (!train_policy())
      return std::move(result_);
    assemble_model();
    return std::move(result_);
  }

 private:
  bool fail(TrainingStatus status, std::string message) {
    result_.status = status;
    result_.message = std::move(message);
    return false;
  }

  bool prepare() {
    const std::string config_error = config_.validate();
    if (!config_error.empty()) {
      return fail(TrainingStatus::kInvalidConfig, "invalid training config: " + config_error);
    }
    const ValidationReport report = validate(dataset_);
    result_.warnings = report.warnings;
    if (!report.ok()) {
      std::string message = "invalid dataset:";
      for (const auto& error : report.errors)
        message += "\n  " + error;
      return fail(TrainingStatus::kInvalidData, message);
    }
    demo_ = dataset_.indices_of(Source::kDemonstration);
    suboptimal_ = dataset_.indices_of(Source::kSuboptimal);
    if (uses_density_models(config_.algorithm) && suboptimal_.empty()) {
      return fail(TrainingStatus::kInvalidData,
                  std::string("invalid dataset:\n  ") + algorithm_name(config_.algorithm) +
                      " needs suboptimal (auxiliary) samples to fit P^, and there are none");
    }
    if (!select_policy_pool())
      return false;
    configure_threads(config_.threads > 0 ? config_.threads : available_cores());
    normalizer_ = Normalizer::fit(dataset_, config_.action_margin, &result_.warnings);
    states_ = normalizer_.normalize_states(dataset_.observations);
    actions_ = normalizer_.normalize_actions(dataset_.actions);
    return true;
  }

  bool select_policy_pool() {
    switch (config_.algorithm) {
      case Algorithm::kBcDemo:
        policy_pool_ = demo_;
        break;
      case Algorithm::kBcTop: {
        if (!dataset_.has_rewards()) {
          return fail(TrainingStatus::kInvalidData,
                      "invalid dataset:\n  bc_top ranks episodes by return and the dataset has "
                      "no rewards");
        }
        auto returns = episode_returns(dataset_);
        std::stable_sort(returns.begin(), returns.end(),
                         [](const auto& a, const auto& b) { return a.second > b.second; });
        const std::size_t keep = std::max<std::size_t>(
            1, static_cast<std::size_t>(std::ceil(config_.top_fraction * returns.size())));
        std::map<std::int64_t, bool> kept;
        for (std::size_t k = 0; k < keep; ++k)
          kept[returns[k].first] = true;
        for (std::int64_t i = 0; i < dataset_.size(); ++i) {
          if (kept.count(dataset_.episode_ids[i]))
            policy_pool_.push_back(i);
        }
        break;
      }
      default:
        policy_pool_.resize(dataset_.size());
        for (std::int64_t i = 0; i < dataset_.size(); ++i)
          policy_pool_[i] = i;
    }
    return true;
  }

  // Runs `first` on a thread of its own and `second` on this one, each with serial products,
  // when the product pool has two or more threads; one after the other otherwise. Each must
  // draw from its own random streams, so that the results do not depend on the thread count.
  template <typename First, typename Second>
  static void side_by_side(First&& first, Second&& second) {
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

  // Both density models. They are independent (the expert model's ADE term reads suboptimal
  // data, not the suboptimal model), so with two or more threads they train at the same time,
  // one per thread, each with serial products: a whole model per core loses nothing to
  // splitting small products, keeps working when the other core is busy, and gives the same
  // models for every thread count. Reports and phase records are merged in phase order.
  bool train_density_models() {
    std::mutex progress_mutex;
    const ProgressCallback serialized = [&](const Progress& report) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      if (progress_)
        progress_(report);
    };
    TrainingResult suboptimal_result, expert_result;
    std::atomic<bool> stop{false};
    bool suboptimal_ok = false, expert_ok = false;
    side_by_side(
        [&] {
          suboptimal_ok = train_suboptimal_vae(suboptimal_result, serialized, &stop);
          if (!suboptimal_ok)
            stop.store(true);
        },
        [&] {
          expert_ok = train_expert_vae(expert_result, serialized, &stop);
          if (!expert_ok)
            stop.store(true);
        });
    for (TrainingResult* part : {&suboptimal_result, &expert_result}) {
      result_.phases.insert(result_.phases.end(), part->phases.begin(), part->phases.end());
      result_.history.insert(result_.history.end(), part->history.begin(), part->history.end());
    }
    if (suboptimal_ok && expert_ok)
      return true;
    // the phase that failed first names the cause; the other was only stopped
    const TrainingResult& failed =
        !suboptimal_ok && !suboptimal_result.message.empty() ? suboptimal_result : expert_result;
    return fail(failed.status, failed.message);
  }

  // ELBO training of P^ on D^
  bool train_suboptimal_vae(TrainingResult& result, const ProgressCallback& progress,
                            const std::atomic<bool>* stop) {
    suboptimal_vae_ = ConditionalVae<float>(
        make_vae_config(config_, dataset_.observation_dim(), dataset_.action_dim()));
    Rng init(stream_seed(config_.seed, 1));
    suboptimal_vae_.initialize(init);
    Adam<float> optimizer(suboptimal_vae_.parameters().size(),
                          AdamConfig{config_.vae_learning_rate});
    BatchSampler sampler(suboptimal_, config_.vae_batch_size, stream_seed(config_.seed, 2));
    Rng noise_rng(stream_seed(config_.seed, 3));
    Eigen::MatrixXf states, actions, noise(suboptimal_vae_.latent_dim(), config_.vae_batch_size);
    PhaseRunner runner(kPhaseSuboptimalVae, config_.vae_steps, config_, progress, cancel_, result,
                       start_, stop);
    for (std::int64_t step = 1; step <= config_.vae_steps; ++step) {
      const auto& batch = sampler.next();
      gather(states_, batch, states);
      gather(actions_, batch, actions);
      noise_rng.fill_normal(noise);
      const ElboTerms terms = suboptimal_vae_.elbo_gradient(states, actions, noise);
      optimizer.step(suboptimal_vae_.parameters(), suboptimal_vae_.gradients());
      if (!runner.record(
              step,
              {{"elbo", terms.loss}, {"reconstruction", terms.reconstruction}, {"kl", terms.kl}})) {
        return false;
      }
    }
    runner.finish();
    return true;
  }

  bool train_expert_vae(TrainingResult& result, const ProgressCallback& progress,
                        const std::atomic<bool>* stop) {
    return train_demonstration_vae(expert_vae_, demo_, 4, kPhaseExpertVae, result, progress, stop);
  }

  // The trust region's scale is chosen on held-out demonstrations (stable modes with the region
  // on): P* again, on the kept demonstration groups only, so that its ratio at the held-out
  // states is an extrapolation, as it is at every state no demonstration visits
  bool train_validation_vae() {
    if (!selects_trust_scale())
      return true;
    const std::vector<std::int64_t> groups =
        demonstration_groups(episodes_of(demo_), config_.weight_support_segments);
    // groups ranked by first appearance; the odd ones are held out
    std::map<std::int64_t, std::size_t> rank;
    for (std::int64_t group : groups)
      rank.emplace(group, rank.size());
    for (std::size_t k = 0; k < demo_.size(); ++k)
      (rank[groups[k]] % 2 == 1 ? held_out_demo_ : kept_demo_).push_back(demo_[k]);
    constexpr std::size_t kMinimum = 8;
    if (held_out_demo_.size() < kMinimum || kept_demo_.size() < kMinimum) {
      result_.warnings.push_back(
          "the trust region's scale was not chosen on held-out demonstrations (" +
          std::to_string(held_out_demo_.size()) + " held out, " +
          std::to_string(kept_demo_.size()) + " kept; 8 of each needed): weight_support_scale " +
          number_text(config_.weight_support_scale) + " is used");
      held_out_demo_.clear();
      kept_demo_.clear();
      return true;
    }
    return train_demonstration_vae(validation_vae_, kept_demo_, 40, kPhaseValidationVae, result_,
                                   progress_, nullptr);
  }

  bool selects_trust_scale() const {
    if (!is_stable(config_.weight_mode) || !(config_.weight_support_scale > 0.0))
      return false;
    const std::vector<std::int64_t> episodes = episodes_of(demo_);
    const std::set<std::int64_t> distinct(episodes.begin(), episodes.end());
    return static_cast<std::int64_t>(distinct.size()) <= config_.weight_support_held_out_episodes;
  }

  std::vector<std::int64_t> episodes_of(const std::vector<std::int64_t>& samples) const {
    std::vector<std::int64_t> episodes(samples.size());
    for (std::size_t k = 0; k < samples.size(); ++k)
      episodes[k] = dataset_.episode_ids[samples[k]];
    return episodes;
  }

  // ELBO on the demonstration samples `demo`, then (ADR) one ADE step pushing the model up on
  // them and down on D^; random streams first_stream .. first_stream + 3
  bool train_demonstration_vae(ConditionalVae<float>& vae, const std::vector<std::int64_t>& demo,
                               std::uint64_t first_stream, const char* phase,
                               TrainingResult& result, const ProgressCallback& progress,
                               const std::atomic<bool>* stop) {
    vae = ConditionalVae<float>(
        make_vae_config(config_, dataset_.observation_dim(), dataset_.action_dim()));
    Rng init(stream_seed(config_.seed, first_stream));
    vae.initialize(init);
    Adam<float> optimizer(vae.parameters().size(), AdamConfig{config_.vae_learning_rate});
    BatchSampler demo_sampler(demo, config_.vae_batch_size,
                              stream_seed(config_.seed, first_stream + 1));
    BatchSampler sub_sampler(suboptimal_, config_.vae_batch_size,
                             stream_seed(config_.seed, first_stream + 2));
    Rng noise_rng(stream_seed(config_.seed, first_stream + 3));
    const bool adversarial =
        config_.algorithm == Algorithm::kAdr && config_.adversarial_weight > 0.0;
    const int latent = vae.latent_dim();
    const int samples = config_.ade_samples;
    Eigen::MatrixXf demo_states, demo_actions, sub_states, sub_actions;
    Eigen::MatrixXf noise(latent, config_.vae_batch_size);
    Eigen::MatrixXf demo_noise(latent, config_.vae_batch_size * samples);
    Eigen::MatrixXf sub_noise(latent, config_.vae_batch_size * samples);
    PhaseRunner runner(phase, config_.vae_steps, config_, progress, cancel_, result, start_, stop);
    for (std::int64_t step = 1; step <= config_.vae_steps; ++step) {
      const auto& demo_batch = demo_sampler.next();
      gather(states_, demo_batch, demo_states);
      gather(actions_, demo_batch, demo_actions);
      noise_rng.fill_normal(noise);
      const ElboTerms terms = vae.elbo_gradient(demo_states, demo_actions, noise);
      optimizer.step(vae.parameters(), vae.gradients());
      Metrics losses = {
          {"elbo", terms.loss}, {"reconstruction", terms.reconstruction}, {"kl", terms.kl}};
      if (adversarial) {
        const auto& sub_batch = sub_sampler.next();
        gather(states_, sub_batch, sub_states);
        gather(actions_, sub_batch, sub_actions);
        noise_rng.fill_normal(sub_noise);
        noise_rng.fill_normal(demo_noise);
        vae.zero_gradients();
        const double ade = vae.ade(sub_states, sub_actions, sub_noise, demo_states, demo_actions,
                                   demo_noise, samples, config_.adversarial_weight, true);
        optimizer.step(vae.parameters(), vae.gradients());
        losses.emplace_back("ade", ade);
      }
      if (!runner.record(step, losses))
        return false;
    }
    runner.finish();
    return true;
  }

  // density ratios of the frozen models over the whole dataset; the stable weights
  bool compute_weights() {
    PhaseRunner runner(kPhaseWeights, 1, config_, progress_, cancel_, result_, start_);
    int samples = is_stable(config_.weight_mode) ? config_.stable_weight_samples
                                                 : config_.reference_weight_samples;
    // the phase costs dataset size x L evaluations of both models: an optional budget bounds L
    if (is_stable(config_.weight_mode) && config_.weight_evaluation_budget > 0) {
      const std::int64_t affordable =
          static_cast<std::int64_t>(config_.weight_evaluation_budget) / dataset_.size();
      samples =
          static_cast<int>(std::max<std::int64_t>(std::min<std::int64_t>(samples, affordable), 8));
    }
    // both models over the whole dataset, side by side, each with its own noise stream
    Rng expert_rng(stream_seed(config_.seed, 8)), suboptimal_rng(stream_seed(config_.seed, 14));
    Eigen::VectorXd suboptimal_log_density;
    side_by_side(
        [&] {
          suboptimal_log_density =
              log_density_of(suboptimal_vae_, states_, actions_, samples, suboptimal_rng);
        },
        [&] {
          expert_log_density_ = log_density_of(expert_vae_, states_, actions_, samples, expert_rng);
        });
    Rng& rng = expert_rng;  // the baseline continues the expert's stream
    const Eigen::VectorXd log_ratio = expert_log_density_ - suboptimal_log_density;
    if (!log_ratio.allFinite()) {
      return fail(TrainingStatus::kDiverged,
                  "training diverged: non-finite log density ratio after the density models; no "
                  "model was written");
    }
    result_.has_weight_statistics = true;
    if (is_stable(config_.weight_mode)) {
      bool degenerate = false;
      Eigen::VectorXd centred = log_ratio;
      if (config_.weight_baseline_actions > 0) {
        centred -= state_baseline(samples, rng);
      }
      // the trust region (if any) is also the share with which each sample counts in the
      // weights' normalisation: weights are relative to where the ratio is trusted
      const bool trust_region = config_.weight_support_scale > 0.0;
      double scale = config_.weight_support_scale, bandwidth = 0.0;
      std::vector<std::pair<double, double>> scale_errors;
      Eigen::MatrixXf references;  // the demonstration states the region is measured from
      double spread = 0.0;
      if (trust_region) {
        std::vector<std::int64_t> groups;
        references_of(demo_, &references, &groups);
        spread = demonstration_spread(references, groups);
      }
      if (trust_region && !held_out_demo_.empty() &&
          !select_trust_scale(suboptimal_log_density, samples, spread, &scale, &scale_errors)) {
        return false;
      }
      if (trust_region)
        bandwidth = std::max(1e-6, scale * spread);
      const Eigen::VectorXd trust =
          trust_region ? trust_of(nearest_distances(states_, references), bandwidth)
                       : Eigen::VectorXd::Ones(dataset_.size());
      Eigen::VectorXd raw;
      const Eigen::VectorXd weights = regression_weights(
          centred, config_.weight_mode, config_.weight_clip, config_.weight_temperature,
          config_.weight_floor, trust, trust_region, &degenerate, &raw);
      if (degenerate) {
        result_.warnings.push_back(
            "every density ratio log P* - log P^ is <= 0: the weights fall back to uniform "
            "(plain BC on all data)");
      }
      const double low = config_.weight_mode == WeightMode::kStableClipped ? 0.0 : -1.0;
      const WeightStatistics raw_statistics =
          weight_statistics(raw, dataset_.sources, low, config_.weight_clip);
      // the statistics describe the weights the regression uses; the clipped fractions are
      // those of the ratio's weights before the floor and the trust region
      result_.weights =
          weight_statistics(weights, dataset_.sources, -std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::infinity());
      result_.weights.fraction_clipped_low = raw_statistics.fraction_clipped_low;
      result_.weights.fraction_clipped_high = raw_statistics.fraction_clipped_high;
      if (trust_region) {
        result_.weights.trust_scale = scale;
        result_.weights.trust_bandwidth = bandwidth;
        result_.weights.auxiliary_trust = mean_over(trust, dataset_.sources, Source::kSuboptimal);
        result_.weights.held_out_errors = scale_errors;
      }
      sample_weights_ = weights.cast<float>();
      result_.sample_weights = sample_weights_;
    } else {
      // reference modes recompute weights per batch; these statistics describe w = -log ratio
      const Eigen::VectorXd reference = -log_ratio;
      result_.weights =
          weight_statistics(reference, dataset_.sources, -std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::infinity());
    }
    result_.weights.separation_auc = separation_auc(log_ratio, dataset_.sources);
    Metrics figures = {{"weight_mean", result_.weights.mean},
                       {"separation_auc", result_.weights.separation_auc},
                       {"importance_samples", static_cast<double>(samples)}};
    if (result_.weights.trust_bandwidth > 0.0) {
      figures.emplace_back("trust_scale", result_.weights.trust_scale);
      figures.emplace_back("trust_bandwidth", result_.weights.trust_bandwidth);
      figures.emplace_back("auxiliary_trust", result_.weights.auxiliary_trust);
    }
    if (!runner.record(1, figures)) {
      return false;
    }
    runner.finish();
    return true;
  }

  // At most 2000 of `samples` (demonstration samples), evenly strided, and their groups
  // (core/trust_region.h): the states the trust region is measured from.
  void references_of(const std::vector<std::int64_t>& samples, Eigen::MatrixXf* states,
                     std::vector<std::int64_t>* groups) const {
    const std::vector<std::int64_t> all_groups =
        demonstration_groups(episodes_of(samples), config_.weight_support_segments);
    const std::size_t stride = std::max<std::size_t>(1, samples.size() / 2000);
    std::vector<std::int64_t> chosen;
    groups->clear();
    for (std::size_t k = 0; k < samples.size(); k += stride) {
      chosen.push_back(samples[k]);
      groups->push_back(all_groups[k]);
    }
    gather(states_, chosen, *states);
  }

  // The scale of the trust region that best predicts the held-out demonstrations' actions
  // (core/trust_region.h): for each candidate, the regression weights that the kept
  // demonstrations' model P*_v would give every sample not held out, with the trust measured
  // from the kept demonstrations, and the error of the weighted mean action of the 32 nearest
  // such samples at (at most 500) held-out states. The smallest scale wins ties. `errors`
  // receives (scale, error) per candidate, and (0, error) of uniform weights (plain BC) first.
  bool select_trust_scale(const Eigen::VectorXd& suboptimal_log_density, int samples, double spread,
                          double* scale, std::vector<std::pair<double, double>>* errors) {
    std::vector<char> held(static_cast<std::size_t>(dataset_.size()), 0);
    for (std::int64_t i : held_out_demo_)
      held[static_cast<std::size_t>(i)] = 1;
    std::vector<std::int64_t> candidates, queries;
    for (std::int64_t i = 0; i < dataset_.size(); ++i) {
      if (!held[static_cast<std::size_t>(i)])
        candidates.push_back(i);
    }
    const std::size_t stride = std::max<std::size_t>(1, held_out_demo_.size() / 500);
    for (std::size_t k = 0; k < held_out_demo_.size(); k += stride)
      queries.push_back(held_out_demo_[k]);
    Eigen::MatrixXf candidate_states, candidate_actions, query_states, query_actions;
    gather(states_, candidates, candidate_states);
    gather(actions_, candidates, candidate_actions);
    gather(states_, queries, query_states);
    gather(actions_, queries, query_actions);
    Rng rng(stream_seed(config_.seed, 44));
    const Eigen::VectorXd validation_log_density = log_density_of(
        validation_vae_, candidate_states, candidate_actions, std::min(samples, 16), rng);
    Eigen::VectorXd log_ratio(static_cast<Eigen::Index>(candidates.size()));
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      log_ratio(static_cast<Eigen::Index>(k)) =
          validation_log_density(static_cast<Eigen::Index>(k)) -
          suboptimal_log_density(candidates[k]);
    }
    if (!log_ratio.allFinite()) {
      return fail(TrainingStatus::kDiverged,
                  "training diverged: non-finite log density ratio of the held-out check of the "
                  "trust region; no model was written");
    }
    Eigen::MatrixXf kept_references;
    std::vector<std::int64_t> kept_groups;  // not needed: the distances are to any kept state
    references_of(kept_demo_, &kept_references, &kept_groups);
    const Eigen::VectorXd distances = nearest_distances(candidate_states, kept_references);
    const int neighbours_per_query = static_cast<int>(std::min<std::size_t>(32, candidates.size()));
    const Eigen::MatrixXi neighbours =
        nearest_neighbours(query_states, candidate_states, neighbours_per_query);
    errors->clear();
    errors->emplace_back(0.0, weighted_neighbour_error(neighbours, query_actions, candidate_actions,
                                                       Eigen::VectorXd::Ones(log_ratio.size())));
    double best = std::numeric_limits<double>::infinity();
    for (double candidate : trust_scale_candidates()) {
      const Eigen::VectorXd trust = trust_of(distances, std::max(1e-6, candidate * spread));
      const Eigen::VectorXd weights = regression_weights(
          log_ratio, config_.weight_mode, config_.weight_clip, config_.weight_temperature,
          config_.weight_floor, trust, true, nullptr, nullptr);
      const double error =
          weighted_neighbour_error(neighbours, query_actions, candidate_actions, weights);
      errors->emplace_back(candidate, error);
      if (error < best) {
        best = error;
        *scale = candidate;
      }
    }
    return true;
  }

  // log Z(s) = log mean_k exp(d(s, a_k) / T) * T for K actions a_k ~ P^(.|s) per sample
  Eigen::VectorXd state_baseline(int samples, Rng& rng) {
    const int actions_per_state = config_.weight_baseline_actions;
    const Eigen::Index count = states_.cols();
    const Eigen::Index expanded = count * actions_per_state;
    Eigen::MatrixXf states(states_.rows(), expanded);
    for (Eigen::Index i = 0; i < count; ++i) {
      for (int k = 0; k < actions_per_state; ++k)
        states.col(i * actions_per_state + k) = states_.col(i);
    }
    Eigen::MatrixXf latent(suboptimal_vae_.latent_dim(), expanded);
    rng.fill_normal(latent);
    const Eigen::MatrixXf actions = suboptimal_vae_.decode(states, latent);
    const Eigen::VectorXd ratio = log_density_of(expert_vae_, states, actions, samples, rng) -
                                  log_density_of(suboptimal_vae_, states, actions, samples, rng);
    const double temperature = config_.weight_temperature;
    Eigen::VectorXd baseline(count);
    for (Eigen::Index i = 0; i < count; ++i) {
      const Eigen::ArrayXd scaled =
          ratio.segment(i * actions_per_state, actions_per_state).array() / temperature;
      const double top = scaled.maxCoeff();
      baseline(i) = temperature * (top + std::log((scaled - top).exp().mean()));
    }
    return baseline;
  }

  bool train_policy() {
    policy_ = Policy<float>(
        policy_shape(dataset_.observation_dim(), dataset_.action_dim(), config_.policy_hidden));
    Rng init(stream_seed(config_.seed, 9));
    policy_.initialize(init);
    AdamConfig adam{config_.policy_learning_rate};
    adam.weight_decay = config_.policy_weight_decay;
    Adam<float> optimizer(policy_.parameters().size(), adam);
    if (config_.algorithm == Algorithm::kDwbc)
      return train_dwbc_policy(optimizer);
    BatchSampler sampler(policy_pool_, config_.policy_batch_size, stream_seed(config_.seed, 10));
    Rng noise_rng(stream_seed(config_.seed, 11));
    const bool density = uses_density_models(config_.algorithm);
    // per-sample weights computed before the policy: ADR's stable modes and DemoDICE's
    const bool stable =
        (density && is_stable(config_.weight_mode)) || config_.algorithm == Algorithm::kDemoDice;
    const bool reference = density && !is_stable(config_.weight_mode);
    // stable weights: batches drawn in proportion to them, then regressed unweighted
    // (DemoDICE regresses uniform batches with its weights in the loss, as its paper does)
    const bool weighted_sampling =
        stable && config_.weighted_sampling && config_.algorithm != Algorithm::kDemoDice;
    std::unique_ptr<WeightedBatchSampler> weighted_sampler;
    if (weighted_sampling) {
      weighted_sampler = std::make_unique<WeightedBatchSampler>(
          policy_pool_, sample_weights_, config_.policy_batch_size, stream_seed(config_.seed, 13));
    }
    const int samples = config_.reference_weight_samples;
    const int batch_size = config_.policy_batch_size;
    Eigen::MatrixXf states, actions, noise(expert_vae_.latent_dim(), batch_size * samples);
    Eigen::VectorXf weights(batch_size), expert_log_p, suboptimal_log_p;
    PhaseRunner runner(kPhasePolicy, config_.policy_steps, config_, progress_, cancel_, result_,
                       start_);
    for (std::int64_t step = 1; step <= config_.policy_steps; ++step) {
      const auto& batch = weighted_sampling ? weighted_sampler->next() : sampler.next();
      gather(states_, batch, states);
      gather(actions_, batch, actions);
      const Eigen::VectorXf* batch_weights = nullptr;
      double factor = 1.0;
      double mean_weight = 1.0;
      if (stable && !weighted_sampling) {
        for (int k = 0; k < batch_size; ++k)
          weights(k) = sample_weights_(batch[k]);
        batch_weights = &weights;
      } else if (reference) {
        // w = log P^(a|s) - log P*(a|s), recomputed on the batch with L samples (detached)
        noise_rng.fill_normal(noise);
        suboptimal_vae_.log_density(states, actions, noise, samples, suboptimal_log_p);
        noise_rng.fill_normal(noise);
        expert_vae_.log_density(states, actions, noise, samples, expert_log_p);
        weights = static_cast<float>(config_.weight_lambda) * (suboptimal_log_p - expert_log_p);
        mean_weight = weights.mean();
        if (config_.weight_mode == WeightMode::kReferenceBatchMean) {
          factor = mean_weight;
        } else {
          batch_weights = &weights;
          factor = static_cast<double>(batch_size) * dataset_.action_dim();
        }
      }
      if (config_.policy_cosine_decay) {
        optimizer.set_learning_rate(
            cosine_learning_rate(config_.policy_learning_rate, step, config_.policy_steps));
      }
      policy_.zero_gradients();
      const double loss =
          policy_.weighted_squared_error(states, actions, batch_weights, factor, true);
      optimizer.step(policy_.parameters(), policy_.gradients());
      Metrics losses = {{"loss", loss}};
      if (reference)
        losses.emplace_back("batch_weight", mean_weight);
      if (!runner.record(step, losses))
        return false;
    }
    runner.finish();
    return true;
  }

  // DemoDICE (core/demodice.h): per step one discriminator step on a demonstration batch and a
  // dataset batch, then one value step on a batch of transitions and of initial states, with
  // the rewards of the discriminator before its step; then the weights of every sample
  bool train_demodice() {
    const int batch_size = config_.policy_batch_size;
    const int state_dim = dataset_.observation_dim(), action_dim = dataset_.action_dim();
    const Transitions transitions = transitions_of(dataset_.episode_ids);
    Rng init(stream_seed(config_.seed, 30));
    ScalarNetwork discriminator(state_dim + action_dim, config_.demodice_hidden,
                                config_.demodice_learning_rate, init);
    ScalarNetwork value(state_dim, config_.demodice_hidden, config_.demodice_learning_rate, init);
    BatchSampler demo_sampler(demo_, batch_size, stream_seed(config_.seed, 31));
    BatchSampler all_sampler(policy_pool_, batch_size, stream_seed(config_.seed, 32));
    BatchSampler initial_sampler(transitions.initial, batch_size, stream_seed(config_.seed, 33));
    Rng penalty_rng(stream_seed(config_.seed, 34));
    const Eigen::Index batch = batch_size;
    Eigen::MatrixXf pairs(state_dim + action_dim, 2 * batch), value_inputs(state_dim, 3 * batch);
    Eigen::MatrixXf interpolates(state_dim + action_dim, 2 * batch);
    Eigen::VectorXf logits, expert_gradient, union_gradient, logit_gradient(2 * batch);
    Eigen::VectorXf rewards(batch), values, initial_gradient, value_gradient, next_gradient;
    Eigen::VectorXf output_gradient(3 * batch);
    const double gamma = config_.demodice_gamma, alpha = config_.demodice_alpha;
    PhaseRunner runner(kPhaseDemoDice, config_.demodice_steps, config_, progress_, cancel_, result_,
                       start_);
    for (std::int64_t step = 1; step <= config_.demodice_steps; ++step) {
      const auto& demo_batch = demo_sampler.next();
      const auto& all_batch = all_sampler.next();
      for (Eigen::Index k = 0; k < batch; ++k) {
        pairs.col(k) << states_.col(demo_batch[k]), actions_.col(demo_batch[k]);
        pairs.col(batch + k) << states_.col(all_batch[k]), actions_.col(all_batch[k]);
      }
      logits = discriminator.forward(pairs).row(0).transpose();
      const double discriminator_loss = demodice_discriminator_loss(
          logits.head(batch), logits.tail(batch), &expert_gradient, &union_gradient);
      logit_gradient << expert_gradient, union_gradient;
      discriminator.backward(logit_gradient);
      if (config_.demodice_gradient_penalty > 0.0) {
        // at points between a demonstration and a dataset sample, and between two dataset
        // samples (the paper's interpolates)
        for (Eigen::Index k = 0; k < batch; ++k) {
          const float share = static_cast<float>(penalty_rng.uniform());
          const Eigen::Index other = batch + static_cast<Eigen::Index>(penalty_rng.index(batch));
          interpolates.col(k) = share * pairs.col(k) + (1.0f - share) * pairs.col(batch + k);
          interpolates.col(batch + k) =
              share * pairs.col(other) + (1.0f - share) * pairs.col(batch + k);
        }
        discriminator.add_gradient_penalty(interpolates, config_.demodice_gradient_penalty);
      }
      discriminator.step();
      // the value step on the same dataset batch: r = z, clipped
      rewards = logits.tail(batch).cwiseMax(-kDemoDiceMaxReward).cwiseMin(kDemoDiceMaxReward);
      const auto& initial_batch = initial_sampler.next();
      for (Eigen::Index k = 0; k < batch; ++k) {
        value_inputs.col(k) = states_.col(initial_batch[k]);
        value_inputs.col(batch + k) = states_.col(all_batch[k]);
        value_inputs.col(2 * batch + k) = states_.col(transitions.next[all_batch[k]]);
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
    Eigen::MatrixXf all_pairs(state_dim + action_dim, dataset_.size());
    all_pairs << states_, actions_;
    const Eigen::VectorXd reward = discriminator.evaluate(all_pairs)
                                       .cwiseMax(-kDemoDiceMaxReward)
                                       .cwiseMin(kDemoDiceMaxReward);
    const Eigen::VectorXd state_value = value.evaluate(states_);
    Eigen::VectorXd advantage(dataset_.size());
    for (std::int64_t i = 0; i < dataset_.size(); ++i)
      advantage(i) = reward(i) + gamma * state_value(transitions.next[i]) - state_value(i);
    const Eigen::VectorXd weights = demodice_weights(advantage, alpha);
    if (!weights.allFinite()) {
      return fail(TrainingStatus::kDiverged,
                  "training diverged: non-finite DemoDICE weights; no model was written");
    }
    result_.has_weight_statistics = true;
    result_.weights =
        weight_statistics(weights, dataset_.sources, -std::numeric_limits<double>::infinity(),
                          std::numeric_limits<double>::infinity());
    result_.weights.separation_auc = separation_auc(advantage, dataset_.sources);
    sample_weights_ = weights.cast<float>();
    result_.sample_weights = sample_weights_;
    runner.finish();
    return true;
  }

  // DWBC (core/dwbc.h): per step a demonstration batch and a dataset batch; the discriminator
  // sees the policy's current fit of each sample, takes one step, and its logits weight the
  // policy's regression of both batches (same network, optimiser and schedule as the others)
  bool train_dwbc_policy(Adam<float>& optimizer) {
    const int batch_size = config_.policy_batch_size;
    const int state_dim = dataset_.observation_dim(), action_dim = dataset_.action_dim();
    BatchSampler demo_sampler(demo_, batch_size, stream_seed(config_.seed, 20));
    BatchSampler all_sampler(policy_pool_, batch_size, stream_seed(config_.seed, 21));
    Rng init(stream_seed(config_.seed, 22));
    DwbcDiscriminator discriminator(state_dim, action_dim, config_.dwbc_hidden,
                                    config_.dwbc_learning_rate, init);
    const std::int64_t both = 2 * static_cast<std::int64_t>(batch_size);
    std::vector<std::int64_t> batch(both);
    Eigen::MatrixXf states, actions, inputs(state_dim + action_dim + 1, both);
    Eigen::VectorXf demo_logits, all_logits, demo_weights, all_weights, weights(both);
    PhaseRunner runner(kPhasePolicy, config_.policy_steps, config_, progress_, cancel_, result_,
                       start_);
    for (std::int64_t step = 1; step <= config_.policy_steps; ++step) {
      const auto& demo_batch = demo_sampler.next();
      std::copy(demo_batch.begin(), demo_batch.end(), batch.begin());
      const auto& all_batch = all_sampler.next();
      std::copy(all_batch.begin(), all_batch.end(), batch.begin() + batch_size);
      gather(states_, batch, states);
      gather(actions_, batch, actions);
      // the discriminator's inputs: (s, a, the policy's fit of a at s)
      const Eigen::MatrixXf& predicted = policy_.forward(states);
      inputs.topRows(state_dim) = states;
      inputs.middleRows(state_dim, action_dim) = actions;
      for (Eigen::Index k = 0; k < both; ++k) {
        const float error = (predicted.col(k) - actions.col(k)).squaredNorm() / action_dim;
        inputs(state_dim + action_dim, k) = dwbc_fit_feature(error);
      }
      const double risk =
          discriminator.step(inputs, batch_size, config_.dwbc_eta, &demo_logits, &all_logits);
      dwbc_policy_weights(demo_logits, all_logits, config_.dwbc_alpha, config_.dwbc_eta,
                          &demo_weights, &all_weights);
      weights << demo_weights, all_weights;
      if (config_.policy_cosine_decay) {
        optimizer.set_learning_rate(
            cosine_learning_rate(config_.policy_learning_rate, step, config_.policy_steps));
      }
      // mean over each batch of its weighted error (the factor 2 undoes the mean over both), on
      // the forward pass the discriminator's inputs came from
      policy_.zero_gradients();
      const double loss = policy_.weighted_squared_error_of_forward(actions, &weights, 2.0, true);
      optimizer.step(policy_.parameters(), policy_.gradients());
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

  void assemble_model() {
    Model& model = result_.model;
    model.observation_dim = dataset_.observation_dim();
    model.action_dim = dataset_.action_dim();
    model.normalizer = normalizer_;
    model.policy_shape = policy_.shape();
    model.policy_parameters = policy_.parameters();
    model.has_density_models = uses_density_models(config_.algorithm);
    if (model.has_density_models) {
      model.expert_vae_config = expert_vae_.config();
      model.expert_vae_parameters = expert_vae_.parameters();
      model.suboptimal_vae_config = suboptimal_vae_.config();
      model.suboptimal_vae_parameters = suboptimal_vae_.parameters();
    }
    model.training_config = config_.to_key_values();
    model.dataset_summary = summarize(dataset_);
    // metrics: final losses and weight statistics (no wall times: the file must be
    // reproducible byte for byte)
    for (const PhaseMetrics& phase : result_.phases) {
      for (const auto& [name, value] : phase.final_losses) {
        model.metrics.emplace_back(phase.phase + "/" + name, value);
      }
    }
    if (result_.has_weight_statistics) {
      const WeightStatistics& w = result_.weights;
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
      gather(states_, demo_, demo_states);
      const Eigen::MatrixXf demo_policy_actions = policy_.forward(demo_states);
      Rng rng(stream_seed(config_.seed, 12));
      const Eigen::VectorXd demo_density =
          log_density_of(expert_vae_, demo_states, demo_policy_actions, 16, rng);
      for (double q : {0.01, 0.05, 0.5}) {
        model.metrics.emplace_back(
            "expert_log_density/policy_on_demo_q" + std::to_string(int(q * 100)),
            quantile(demo_density, q));
      }
    }
  }

  const Dataset& dataset_;
  const TrainerConfig& config_;
  const ProgressCallback& progress_;
  const std::atomic<bool>* cancel_;
  TrainingResult result_;
  Clock::time_point start_;
  std::vector<std::int64_t> demo_, suboptimal_, policy_pool_;
  Normalizer normalizer_;
  Eigen::MatrixXf states_, actions_;
  ConditionalVae<float> suboptimal_vae_, expert_vae_;
  ConditionalVae<float> validation_vae_;  ///< P* of the kept demonstrations (trust region)
  std::vector<std::int64_t> kept_demo_, held_out_demo_;
  Eigen::VectorXd expert_log_density_;
  Eigen::VectorXf sample_weights_;
  Policy<float> policy_;
};

}  // namespace

TrainingResult train(const Dataset& dataset, const TrainerConfig& config,
                     const ProgressCallback& progress, const std::atomic<bool>* cancel) {
  return Pipeline(dataset, config, progress, cancel).run();
}

}  // namespace adr_imitation::core
