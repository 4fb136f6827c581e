// Every hyperparameter of the trainer in one struct, with presets and a key/value form used by
// the model file, YAML configs and command-line overrides.
#pragma once

#include <cstdint>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "adr_imitation/core/weighting.h"

namespace adr_imitation::core {

/// What the trainer fits: one enumerator per line of the registry core/trainer_algorithms.h, in
/// its order (kAdr, kAdrNoAde, kBcDemo, ...).
enum class Algorithm {
#define ADR_TRAINER_ALGORITHM(enumerator, name, instance) enumerator,
#include "adr_imitation/core/trainer_algorithms.h"
#undef ADR_TRAINER_ALGORITHM
};

/// The algorithm's name in configs and on command lines ("adr", "adr_no_ade", ...; the
/// registry core/trainer_algorithms.h); "unknown" for a value outside it.
const char* algorithm_name(Algorithm algorithm);
/// Sets `algorithm` to the registered algorithm called `name`; false (and `algorithm` left as
/// it was) when there is none.
bool parse_algorithm(const std::string& name, Algorithm* algorithm);
/// Every registered algorithm's name, in the registry's order.
const std::vector<std::string>& algorithm_names();
/// True for the algorithms that train density models (the two VAEs; the model carries them).
bool uses_density_models(Algorithm algorithm);

using KeyValues = std::vector<std::pair<std::string, std::string>>;

struct TrainerConfig {
  /// The default is ADR without ADE: on the benchmark's target cells (LfD(5), medium and replay,
  /// 3 tasks, 3 seeds) it scored 78.4 against 71.9 with ADE at lambda_adv = 0.01 (same 3000 VAE
  /// steps), higher in 4 of 6 cells, and trains 4-5x faster (docs/benchmark_history.md). kAdr
  /// keeps ADE one setting away; the reference preset uses it as the paper does.
  Algorithm algorithm = Algorithm::kAdrNoAde;
  /// The default was chosen from the full benchmark table (docs/benchmark_history.md, the
  /// quick-scale table): stable_exponential scored higher than stable_clipped in 17 of 18
  /// task/regime/LfD cells and tied it on the synthetic problem.
  WeightMode weight_mode = WeightMode::kStableExponential;
  std::uint64_t seed = 0;
  /// Threads of the batched products (core/thread_pool.h); 0 = the cores available to the
  /// process (affinity mask and cgroup quota). The model is the same for any count >= 2 (one
  /// thread rounds the unsplit products differently).
  int threads = 0;

  // density models (both VAEs)
  std::vector<int> vae_hidden = {256, 256};
  int vae_latent_dim = 0;  ///< 0 = 2 * action_dim
  /// KL weight of the ELBO; it also sets the decoder's sigma = sqrt(beta / 4) of the density
  /// estimate. 0.125 (sigma 0.18 in normalised action units) resolves the expert's actions
  /// sharply enough to tell them from near-miss auxiliary actions; the paper's 0.5 (sigma 0.35,
  /// the reference preset) blurs them: on the 9 LfD(5) cells of the benchmark 0.125 scored 91.2
  /// against 84.6 (constant policy rate; README, "The default").
  double vae_beta = 0.125;
  double vae_learning_rate = 1e-3;
  int vae_batch_size = 256;
  /// 12000 scored best of 3000/6000/12000/24000 on the target cells (78.4/81.7/83.1/75.3, at
  /// beta 0.5 and a constant policy rate; docs/benchmark_history.md)
  std::int64_t vae_steps = 12000;
  double vae_log_std_min = -4.0;
  double vae_log_std_max = 15.0;

  // adversarial density estimation on the expert VAE
  /// lambda_adv of kAdr (kAdrNoAde ignores it); 0 disables ADE. The paper uses 1 (reference
  /// preset); the default is 0.01 because lambda_adv = 1 pushes P* down on the expert-quality part
  /// of D^ as well and measurably ruins the weights (README, "ADE strength").
  double adversarial_weight = 0.01;
  int ade_samples = 10;  ///< importance samples L inside ADE

  // weights
  int reference_weight_samples = 1;  ///< L of the reference modes (recomputed every batch)
  int stable_weight_samples = 64;    ///< L of the stable modes (computed once)
  /// Bound on the stable modes' weights phase: at most this many importance samples over the
  /// whole dataset (both density models evaluate each), i.e. L = min(stable_weight_samples,
  /// budget / samples), but at least 8. The phase's cost is proportional to samples x L;
  /// 0 = no bound.
  int weight_evaluation_budget = 0;
  /// K actions drawn from P^(.|s) per sample give each state a baseline log Z(s) =
  /// log mean_k exp(d(s, a_k) / T) that the stable weights are measured against, so that states
  /// outside the demonstrations' support (where P* is low for every action) are not dropped as a
  /// whole. 0 (the default) turns it off: on the synthetic problem it cost accuracy (0.0130 vs
  /// 0.0111 MSE, 3 seeds) and on the pendulum it did not rescue stable_clipped.
  int weight_baseline_actions = 0;
  double weight_lambda = 1.0;  ///< lambda of the reference modes
  /// Upper bound of the stable modes' regression weights, which have mean 1 (>= 1): no sample
  /// weighs more than weight_clip times the average (core::bound_weights).
  double weight_clip = 10.0;
  /// T of kStableExponential; 0 = chosen per dataset on held-out demonstrations among
  /// weight_temperature_candidates() (one more VAE training, phase vae_validation, with any
  /// number of demonstration episodes).
  double weight_temperature = 1.0;
  /// beta of the stable modes' log ratio log P* - beta log P^ (1 = ADR's density ratio; 0 =
  /// the demonstrator's likelihood alone).
  double weight_ratio_exponent = 1.0;
  /// Stable modes: give every demonstration sample the median of the demonstrations' log
  /// ratios, so that the density ratio weights the auxiliary data and never singles out a few
  /// demonstration steps: an imperfect demonstrator's mistakes, which P* has seen and the
  /// auxiliary data never takes, have the largest ratio. Default on since 2026-12-18 (36 cells,
  /// one seed: imperfect demonstrations +21 and +13 points at LfD(1) and LfD(5), clean
  /// demonstrations unchanged; docs/evaluation.md); the reference preset turns it off.
  bool weight_demonstration_median = true;
  /// Added to every stable weight before the mean normalisation: a floor that keeps samples the
  /// density ratio rejects in the regression at a small share (states only D^ visits keep data).
  double weight_floor = 0.0;
  /// Trust region of the density ratio in state space (0 = off): each sample's weight is
  /// blended towards 1 (plain BC) by c = exp(-(r / h)^2 / 2), r = distance of its state to the
  /// nearest demonstration state, h = this factor times the 90th percentile of the distances of
  /// demonstration states to the nearest state of another demonstration episode (normalised
  /// state units; with one episode, of another segment of it: weight_support_segments). Default
  /// 2, chosen on the task
  /// suite (docs/benchmark_history.md): without it P* extrapolates wrongly at states the
  /// demonstrations never visit and ADR fails on the pendulum; too small a region hands the
  /// cartpole and the reacher back to BC-all. The ratio's weights are normalised to mean 1 with
  /// each sample counted by its c, so that the extrapolation far from the demonstrations does
  /// not set their scale. The reference preset turns it off.
  double weight_support_scale = 2.0;
  /// With a single demonstration episode, the trust region's bandwidth is measured leaving out
  /// one of this many contiguous segments of it in turn: how far the ratio must reach from the
  /// rest of the trajectory. 1 = leave one state out, i.e. the nearest neighbour in time: the
  /// bandwidth then shrinks with the time step, and the weights fall back to plain BC on all
  /// data (docs/evaluation.md, "One demonstration").
  int weight_support_segments = 5;
  /// With at most this many demonstration episodes (0 = never), the trust region's scale is
  /// chosen on held-out demonstrations instead of being weight_support_scale (which stays the
  /// fallback when there are too few demonstration samples): the demonstrations' groups
  /// (episodes, or the segments of a single one) are split into kept (even) and held-out (odd);
  /// P* is trained again on the kept ones (one more VAE training: phase vae_validation), and
  /// the scale of 0.25, 0.5, 1 or 2 whose weights best predict the held-out actions from the
  /// samples around them is used (core/trust_region.h). Default 1: with one demonstration the
  /// check took the nine LfD(1) cells from 63.0 to 70.7; with five it chose too tight a region
  /// on the reacher and cost the LfD(5) cells 11.6 points (docs/evaluation.md).
  int weight_support_held_out_episodes = 1;
  /// Stable modes: draw the policy's batches with probability proportional to the weights and
  /// regress them unweighted. The objective is the same in expectation as uniform batches with
  /// weighted losses, but when the weights concentrate on a few samples (the demonstrations) a
  /// uniform batch spends most of its rows on samples of weight ~0, and the policy sees the
  /// heavy samples only a few times per batch. false restores uniform batches (the reference).
  bool weighted_sampling = true;

  // policy
  std::vector<int> policy_hidden = {256, 256};
  double policy_learning_rate = 1e-3;
  int policy_batch_size = 256;
  std::int64_t policy_steps = 5000;
  double policy_weight_decay = 0.0;
  /// Anneal the policy's learning rate from policy_learning_rate to 0 over policy_steps along a
  /// half cosine (false: constant). Every algorithm shares it, the baselines included. The
  /// score is that of the final policy, and a constant rate leaves the final iterate wherever
  /// the last batches pushed it: on the 9 LfD(5) cells ADR scored 93.4 against 91.2 (README,
  /// "The default"). The reference preset keeps a constant rate, as the paper does.
  bool policy_cosine_decay = true;

  // baselines
  double top_fraction = 0.2;  ///< share of episodes kept by kBcTop
  /// kDwbc (core/dwbc.h): alpha, the weight of the demonstrations' regression (the paper's
  /// 7.5), and eta, the class prior of the positive-unlabelled discriminator: the share of the
  /// data it takes for expert-like. The paper's 0.5 made it take half of the auxiliary data
  /// for expert data (synthetic problem: expert-action MSE 0.24 against 0.021-0.028 at 0.1
  /// over 3 seeds; BC-all 0.34).
  double dwbc_alpha = 7.5;
  double dwbc_eta = 0.1;
  std::vector<int> dwbc_hidden = {256, 256};  ///< the discriminator's hidden layers
  double dwbc_learning_rate = 1e-3;           ///< the discriminator's Adam rate
  /// kDemoDice (core/demodice.h): alpha, the KL penalty towards the dataset's distribution
  /// (the paper's 0.05), the discount gamma, the steps of the discriminator and value
  /// networks (one of each per step), their hidden layers and Adam rate, and the coefficient
  /// of the discriminator's gradient penalty (the paper's 10; 0 = none).
  double demodice_alpha = 0.05;
  double demodice_gradient_penalty = 10.0;
  double demodice_gamma = 0.99;
  std::int64_t demodice_steps = 5000;
  std::vector<int> demodice_hidden = {256, 256};
  double demodice_learning_rate = 3e-4;

  // normalisation
  double action_margin = 0.05;  ///< the data's action range is widened by this before [-1, 1]

  std::int64_t progress_interval = 100;  ///< steps between progress callbacks

  /// The paper's reference hyperparameters (hidden 750, batch 64, 1e5 VAE / 5e5 policy steps,
  /// policy lr 1e-4, reference batch-mean weights, L = 1).
  static TrainerConfig reference();
  /// The product's defaults (this struct's initial values).
  static TrainerConfig product_default() { return {}; }
  /// Small and fast, for tests and smoke runs.
  static TrainerConfig quick();

  /// Empty when the values are usable; otherwise the first problem, naming the key.
  std::string validate() const;
  /// Every field as (key, value) text, in a fixed order.
  KeyValues to_key_values() const;
  /// Sets one field from text; returns an error message naming the key, or "" on success.
  std::string set(const std::string& key, const std::string& value);
  /// Applies set() for each pair; stops at the first error.
  std::string apply(const KeyValues& values);
  /// Parses "preset" names: "default", "reference", "quick".
  static bool from_preset(const std::string& name, TrainerConfig* config);
};

/// A hyperparameter whose value differs from a reference configuration's: its key (as in
/// TrainerConfig::to_key_values()), its value and the reference's value, both as text.
using ConfigDifference = std::tuple<std::string, std::string, std::string>;

/// The keys whose values in `config` and `defaults` differ, in the order of
/// TrainerConfig::to_key_values(), each with config's value and then defaults' (for
/// weight_temperature 4 against the default preset: ("weight_temperature", "4", "1")). Empty
/// when the two agree on every key.
std::vector<ConfigDifference> differences_from(const TrainerConfig& config,
                                               const TrainerConfig& defaults);

}  // namespace adr_imitation::core
