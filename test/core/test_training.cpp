// Optimiser, density models and the training pipeline on synthetic data.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <vector>

#include "adr_imitation/core/adam.h"
#include "adr_imitation/core/gemm.h"
#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/core/progress_reporter.h"
#include "adr_imitation/core/random.h"
#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/core/trainer.h"
#include "synthetic_error.h"

namespace adr_imitation::core {
namespace {

using testing::policy_error;

TEST(Adam, MatchesHandComputedSteps) {
  // p = 1, g = 0.5 then g = -0.25, lr 0.1, torch defaults otherwise
  Adam<double> adam(1, AdamConfig{0.1});
  Eigen::VectorXd p(1), g(1);
  p << 1.0;
  g << 0.5;
  adam.step(p, g);
  // m = 0.05, v = 0.00025; m_hat = 0.5, v_hat = 0.25 -> p = 1 - 0.1 * 0.5 / (0.5 + 1e-8)
  EXPECT_NEAR(p(0), 1.0 - 0.1 * 0.5 / (0.5 + 1e-8), 1e-12);
  g << -0.25;
  adam.step(p, g);
  const double m = 0.9 * 0.05 + 0.1 * -0.25;
  const double v = 0.999 * 0.00025 + 0.001 * 0.0625;
  const double expected =
      1.0 - 0.1 * 0.5 / (0.5 + 1e-8) -
      0.1 / (1 - 0.81) * m / (std::sqrt(v) / std::sqrt(1 - 0.999 * 0.999) + 1e-8);
  EXPECT_NEAR(p(0), expected, 1e-12);
}

TEST(Adam, CosineLearningRateAnnealsFromTheBaseToZero) {
  EXPECT_DOUBLE_EQ(cosine_learning_rate(1e-3, 1, 100), 1e-3);
  EXPECT_NEAR(cosine_learning_rate(1e-3, 51, 100), 0.5e-3, 1e-15);
  EXPECT_NEAR(cosine_learning_rate(1e-3, 26, 100), 1e-3 * (1.0 + std::sqrt(0.5)) / 2.0, 1e-15);
  const double last = cosine_learning_rate(1e-3, 100, 100);
  EXPECT_GT(last, 0.0);
  EXPECT_LT(last, 1e-6);
  for (std::int64_t step = 2; step <= 100; ++step)
    EXPECT_LT(cosine_learning_rate(1e-3, step, 100), cosine_learning_rate(1e-3, step - 1, 100));
}

TEST(Adam, WeightDecayIsAddedToTheGradient) {
  Adam<double> with_decay(1, AdamConfig{0.1, 0.9, 0.999, 1e-8, 0.5});
  Adam<double> plain(1, AdamConfig{0.1});
  Eigen::VectorXd p1(1), p2(1), g(1), g_decayed(1);
  p1 << 2.0;
  p2 << 2.0;
  g << 0.1;
  g_decayed << 0.1 + 0.5 * 2.0;
  with_decay.step(p1, g);
  plain.step(p2, g_decayed);
  EXPECT_DOUBLE_EQ(p1(0), p2(0));
}

// The float update (one fused pass per ISA) against double Adam on the same numbers, and the
// same bits from every kernel the CPU runs: the update's model must not depend on the CPU's ISA.
TEST(Adam, FloatUpdateIsTheFormulaAndTheSameOnEveryKernel) {
  const GemmKernel original = gemm_kernel();
  const Eigen::Index size = 100003;  // several segments and a ragged end
  for (const double decay : {0.0, 1e-2}) {
    Rng rng(5);
    Eigen::VectorXf start(size);
    rng.fill_normal(start);
    std::vector<Eigen::VectorXf> gradients(6, Eigen::VectorXf(size));
    for (Eigen::VectorXf& gradient : gradients) {
      rng.fill_normal(gradient);
      gradient *= 0.01f;
    }
    gradients[2](7) = 0.0f;  // v stays > 0, m passes through zero
    AdamConfig config{1e-3};
    config.weight_decay = decay;
    Eigen::VectorXd reference = start.cast<double>();
    Adam<double> exact(size, config);
    for (const Eigen::VectorXf& gradient : gradients)
      exact.step(reference, gradient.cast<double>());
    std::vector<Eigen::VectorXf> results;
    for (const GemmKernel kernel : {GemmKernel::kEigen, GemmKernel::kAvx2, GemmKernel::kAvx512}) {
      if (!set_gemm_kernel(kernel))
        continue;
      Eigen::VectorXf parameters = start;
      Adam<float> adam(size, config);
      for (const Eigen::VectorXf& gradient : gradients)
        adam.step(parameters, gradient);
      // six steps of lr 1e-3 move each parameter by about 6e-3; float rounding of parameters
      // of up to ~5 (ulp 4.8e-7) stays below 1e-5, a wrong formula (say a bias correction) not
      EXPECT_LT((parameters.cast<double>() - reference).cwiseAbs().maxCoeff(), 1e-5)
          << gemm_kernel_name(kernel);
      results.push_back(parameters);
    }
    set_gemm_kernel(original);
    ASSERT_FALSE(results.empty());
    for (const Eigen::VectorXf& result : results)
      EXPECT_EQ(0, std::memcmp(result.data(), results.front().data(), sizeof(float) * size));
  }
}

// states uniform, two behaviours a = +tanh(s0) and a = -tanh(s0) (+ noise)
void behaviour_data(Rng& rng, int count, double sign, Eigen::MatrixXf& states,
                    Eigen::MatrixXf& actions) {
  states.resize(2, count);
  actions.resize(1, count);
  for (int i = 0; i < count; ++i) {
    states(0, i) = static_cast<float>(rng.uniform(-2, 2));
    states(1, i) = static_cast<float>(rng.uniform(-2, 2));
    actions(0, i) = static_cast<float>(sign * 0.8 * std::tanh(states(0, i)) + 0.05 * rng.normal());
  }
}

ConditionalVae<float> fit_vae(const Eigen::MatrixXf& states, const Eigen::MatrixXf& actions,
                              int steps, std::vector<double>* losses) {
  VaeConfig config;
  config.state_dim = 2;
  config.action_dim = 1;
  config.hidden = {64, 64};
  ConditionalVae<float> vae(config);
  Rng rng(4);
  vae.initialize(rng);
  Adam<float> adam(vae.parameters().size(), AdamConfig{1e-3});
  Eigen::MatrixXf s(2, 128), a(1, 128), noise(vae.latent_dim(), 128);
  for (int step = 0; step < steps; ++step) {
    for (int k = 0; k < 128; ++k) {
      const auto index = static_cast<Eigen::Index>(rng.index(states.cols()));
      s.col(k) = states.col(index);
      a.col(k) = actions.col(index);
    }
    rng.fill_normal(noise);
    vae.zero_gradients();
    const ElboTerms terms = vae.elbo(s, a, noise, true);
    adam.step(vae.parameters(), vae.gradients());
    if (losses != nullptr)
      losses->push_back(terms.loss);
  }
  return vae;
}

TEST(DensityModels, ElboDecreasesOnSyntheticData) {
  Rng rng(1);
  Eigen::MatrixXf states, actions;
  behaviour_data(rng, 2000, 1.0, states, actions);
  std::vector<double> losses;
  fit_vae(states, actions, 600, &losses);
  double first = 0.0, last = 0.0;
  for (int i = 0; i < 50; ++i) {
    first += losses[i] / 50;
    last += losses[losses.size() - 1 - i] / 50;
  }
  EXPECT_LT(last, 0.5 * first) << "first " << first << " last " << last;
}

TEST(DensityModels, RatioSeparatesTwoKnownBehaviours) {
  Rng rng(2);
  Eigen::MatrixXf good_states, good_actions, bad_states, bad_actions;
  behaviour_data(rng, 2000, 1.0, good_states, good_actions);
  behaviour_data(rng, 2000, -1.0, bad_states, bad_actions);
  ConditionalVae<float> good = fit_vae(good_states, good_actions, 800, nullptr);
  ConditionalVae<float> bad = fit_vae(bad_states, bad_actions, 800, nullptr);
  // held-out samples of both behaviours; only where the behaviours differ (|s0| > 0.5)
  Eigen::MatrixXf test_good_s, test_good_a, test_bad_s, test_bad_a;
  behaviour_data(rng, 500, 1.0, test_good_s, test_good_a);
  behaviour_data(rng, 500, -1.0, test_bad_s, test_bad_a);
  Eigen::MatrixXf states(2, 1000), actions(1, 1000);
  states << test_good_s, test_bad_s;
  actions << test_good_a, test_bad_a;
  const Eigen::VectorXd ratio = log_density_of(good, states, actions, 32, rng) -
                                log_density_of(bad, states, actions, 32, rng);
  std::vector<Source> labels(1000, Source::kSuboptimal);
  std::vector<Eigen::Index> kept;
  for (int i = 0; i < 1000; ++i) {
    if (std::abs(states(0, i)) > 0.5)
      kept.push_back(i);
    if (i < 500)
      labels[i] = Source::kDemonstration;
  }
  Eigen::VectorXd kept_ratio(kept.size());
  std::vector<Source> kept_labels;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    kept_ratio(k) = ratio(kept[k]);
    kept_labels.push_back(labels[kept[k]]);
  }
  EXPECT_GT(separation_auc(kept_ratio, kept_labels), 0.97);
}

SyntheticProblem small_problem(std::uint64_t seed) {
  SyntheticProblemConfig config;
  config.seed = seed;
  return make_synthetic_problem(config);
}

TEST(OfflineImitation, StableAdrBeatsBehaviourCloningOnTheSyntheticProblem) {
  // few demonstrations, auxiliary data a mix of expert, wrong and random episodes: the stable
  // ADR weights keep the expert-like auxiliary samples and drop the rest
  const SyntheticProblem problem = small_problem(7);
  TrainerConfig config = TrainerConfig::quick();
  config.seed = 3;
  // 8-D states, 2 demonstration episodes: P* extrapolates well here and the state-space trust
  // region (on by default for the tasks) would hand most samples back to plain BC
  config.weight_support_scale = 0.0;
  std::map<std::string, double> errors;
  for (const auto& [name, algorithm, mode] :
       std::vector<std::tuple<std::string, Algorithm, WeightMode>>{
           {"adr_stable_clipped", Algorithm::kAdr, WeightMode::kStableClipped},
           {"adr_stable_exponential", Algorithm::kAdr, WeightMode::kStableExponential},
           {"adr_no_ade_stable_clipped", Algorithm::kAdrNoAde, WeightMode::kStableClipped},
           {"adr_reference_batch_mean", Algorithm::kAdr, WeightMode::kReferenceBatchMean},
           {"adr_reference_per_sample", Algorithm::kAdr, WeightMode::kReferencePerSample},
           {"bc_demo", Algorithm::kBcDemo, WeightMode::kStableClipped},
           {"bc_all", Algorithm::kBcAll, WeightMode::kStableClipped},
           {"bc_top", Algorithm::kBcTop, WeightMode::kStableClipped}}) {
    TrainerConfig variant = config;
    variant.algorithm = algorithm;
    variant.weight_mode = mode;
    errors[name] = policy_error(problem, variant);
    std::printf("  %-28s expert-action MSE %.4f\n", name.c_str(), errors[name]);
  }
  EXPECT_LT(errors["adr_stable_clipped"], errors["bc_demo"]);
  EXPECT_LT(errors["adr_stable_clipped"], errors["bc_all"]);
  EXPECT_LT(errors["adr_stable_exponential"], errors["bc_all"]);
  EXPECT_LT(errors["adr_no_ade_stable_clipped"], errors["bc_demo"]);
  EXPECT_LT(errors["adr_no_ade_stable_clipped"], errors["bc_all"]);
}

TEST(Trainer, SupportTrustRegionBlendsFarSamplesTowardsUniformWeights) {
  const SyntheticProblem problem = small_problem(5);
  TrainerConfig config = TrainerConfig::quick();
  config.vae_steps = 100;
  config.policy_steps = 10;
  config.weight_support_scale = 0.0;
  config.weight_clip = 1e9;  // no clipping: the weights are exp(d) over a normalising constant
  const TrainingResult plain = train(problem.dataset, config);
  ASSERT_TRUE(plain.ok()) << plain.message;
  ASSERT_EQ(plain.sample_weights.size(), problem.dataset.size());
  EXPECT_NEAR(plain.sample_weights.mean(), 1.0, 1e-4);
  // a vanishing bandwidth trusts the ratio only on the demonstration states themselves: every
  // other sample gets one and the same weight, the demonstrations keep their relative weights
  config.weight_support_scale = 1e-9;
  config.weight_support_held_out_episodes = 0;  // this scale, not one chosen on held-out data
  const TrainingResult trusted = train(problem.dataset, config);
  ASSERT_TRUE(trusted.ok()) << trusted.message;
  const auto demo = problem.dataset.indices_of(Source::kDemonstration);
  const auto other = problem.dataset.indices_of(Source::kSuboptimal);
  const float far_weight = trusted.sample_weights(other.front());
  for (std::int64_t i : other)
    EXPECT_FLOAT_EQ(trusted.sample_weights(i), far_weight);
  const double scale = trusted.sample_weights(demo[0]) / plain.sample_weights(demo[0]);
  double demo_mean = 0.0;
  for (std::int64_t i : demo) {
    EXPECT_NEAR(trusted.sample_weights(i), scale * plain.sample_weights(i),
                1e-4 * plain.sample_weights(i) * scale);
    demo_mean += trusted.sample_weights(i) / static_cast<double>(demo.size());
  }
  // the ratio's weights are normalised over the trusted samples (here: the demonstrations), not
  // over the whole dataset: the demonstrations average one, and so does everything else
  EXPECT_NEAR(demo_mean, 1.0, 1e-4);
  EXPECT_NEAR(far_weight, 1.0, 1e-4);
  config.weight_support_scale = -1.0;
  EXPECT_EQ(train(problem.dataset, config).message,
            "invalid training config: weight_support_scale must be >= 0");
}

// The summary's upper bound is the regression weights' bound, whatever the weighting: with a
// tight bound no weight the policy sees is above it, and the share reported clipped high is the
// share of samples at it.
TEST(Trainer, WeightClipBoundsTheRegressionWeightsAndItsShareIsTrue) {
  const SyntheticProblem problem = small_problem(5);
  TrainerConfig config = TrainerConfig::quick();
  config.vae_steps = 200;
  config.policy_steps = 10;
  for (double temperature : {1.0, 0.0}) {
    config.weight_temperature = temperature;
    config.weight_clip = 1.5;
    const TrainingResult result = train(problem.dataset, config);
    ASSERT_TRUE(result.ok()) << result.message;
    const Eigen::VectorXd weights = result.sample_weights.cast<double>();
    EXPECT_LE(weights.maxCoeff(), 1.5 * (1.0 + 1e-6));
    EXPECT_LE(result.weights.max, 1.5 * (1.0 + 1e-12));
    EXPECT_NEAR(weights.mean(), 1.0, 1e-4);
    const double at_bound =
        static_cast<double>((weights.array() >= 1.5 * (1.0 - 1e-6)).count()) / weights.size();
    EXPECT_GT(result.weights.fraction_clipped_high, 0.0);
    EXPECT_DOUBLE_EQ(result.weights.fraction_clipped_high, at_bound);
  }
  config.weight_clip = 0.5;
  EXPECT_EQ(train(problem.dataset, config).message,
            "invalid training config: weight_clip must be >= 1 (the bound of weights whose mean "
            "is 1; got 0.5)");
}

// The default gives every demonstration sample the median of the demonstrations' ratios: they
// weigh alike (their trust is 1), so a few demonstration steps with an outlying ratio (an
// imperfect demonstrator's mistakes) cannot take the demonstrations' weight; with the option
// off they weigh by their own ratios.
TEST(Trainer, DemonstrationsWeighTheirMedianRatioByDefault) {
  const SyntheticProblem problem = small_problem(5);
  TrainerConfig config = TrainerConfig::quick();
  config.vae_steps = 200;
  config.policy_steps = 10;
  EXPECT_TRUE(config.weight_demonstration_median);
  EXPECT_FALSE(TrainerConfig::reference().weight_demonstration_median);
  const auto demo = problem.dataset.indices_of(Source::kDemonstration);
  const auto spread = [&](const TrainingResult& result) {
    float low = result.sample_weights(demo[0]), high = low;
    for (std::int64_t i : demo) {
      low = std::min(low, result.sample_weights(i));
      high = std::max(high, result.sample_weights(i));
    }
    return high / low;
  };
  const TrainingResult median = train(problem.dataset, config);
  ASSERT_TRUE(median.ok()) << median.message;
  EXPECT_NEAR(spread(median), 1.0f, 1e-5f);
  config.weight_demonstration_median = false;
  const TrainingResult own = train(problem.dataset, config);
  ASSERT_TRUE(own.ok()) << own.message;
  EXPECT_GT(spread(own), 1.5f);
}

// Two demonstration episodes 10 apart (1-D states) set the trust region's bandwidth: auxiliary
// samples midway between them (distance ~5) keep their density-ratio weights, samples 90 away
// are blended all the way to one common weight. A bandwidth from each state's nearest neighbour
// on its own trajectory (0.01 apart) would distrust the midway samples as well.
TEST(Trainer, TrustRegionBandwidthComesFromTheDistanceBetweenDemonstrationEpisodes) {
  Dataset data;
  const int per_episode = 60;
  const double starts[4] = {0.0, 10.0, 5.0, 100.0};  // demo, demo, midway, far
  data.observations.resize(1, 4 * per_episode);
  data.actions.resize(1, 4 * per_episode);
  for (int episode = 0; episode < 4; ++episode) {
    for (int k = 0; k < per_episode; ++k) {
      const int i = episode * per_episode + k;
      data.observations(0, i) = starts[episode] + 0.01 * k;
      // demonstrations act 0.5 (+-0.05); the auxiliary data acts -0.5
      data.actions(0, i) = episode < 2 ? 0.5 + 0.05 * std::sin(1.7 * k) : -0.5;
      data.episode_ids.push_back(episode);
      data.sources.push_back(episode < 2 ? Source::kDemonstration : Source::kSuboptimal);
    }
  }
  TrainerConfig config = TrainerConfig::quick();
  config.vae_steps = 300;
  config.policy_steps = 10;
  config.weight_support_scale = 1.0;
  config.weight_support_held_out_episodes = 0;  // this scale, not one chosen on held-out data
  const TrainingResult result = train(data, config);
  ASSERT_TRUE(result.ok()) << result.message;
  const Eigen::VectorXf& w = result.sample_weights;
  const float far_weight = w(3 * per_episode);
  for (int k = 0; k < per_episode; ++k) {
    EXPECT_NEAR(w(3 * per_episode + k), far_weight, 1e-3 * far_weight) << "far sample " << k;
    // the ratio rejects the midway actions (-0.5 where the demonstrations act 0.5), and the
    // trust region lets it
    EXPECT_LT(w(2 * per_episode + k), 0.5f * far_weight) << "midway sample " << k;
  }
}

// One demonstration episode (1-D states 0.01 apart over 0.6) and auxiliary samples acting
// otherwise just past its end (0.06 to 0.11 beyond its last state). Left out a state at a time,
// the bandwidth would be the step between neighbours in time (0.01), the trust of those samples
// e^-18 or less, and their weights plain BC's, like samples 100 away. Left out a segment at a
// time, the bandwidth is how far the trajectory's segments lie from each other, and the ratio
// decides there.
TEST(Trainer, OneDemonstrationGivesTheTrustRegionTheSpreadOfItsSegments) {
  Dataset data;
  const int per_episode = 60;
  const double starts[3] = {0.0, 0.65, 100.0};  // demonstration, just past its end, far
  data.observations.resize(1, 3 * per_episode);
  data.actions.resize(1, 3 * per_episode);
  for (int episode = 0; episode < 3; ++episode) {
    for (int k = 0; k < per_episode; ++k) {
      const int i = episode * per_episode + k;
      const double step = episode == 1 ? 0.001 : 0.01;  // the near samples span 0.65 to 0.71
      data.observations(0, i) = starts[episode] + step * k;
      data.actions(0, i) = episode == 0 ? 0.5 + 0.05 * std::sin(1.7 * k) : -0.5;
      data.episode_ids.push_back(episode);
      data.sources.push_back(episode == 0 ? Source::kDemonstration : Source::kSuboptimal);
    }
  }
  TrainerConfig config = TrainerConfig::quick();
  config.vae_steps = 300;
  config.policy_steps = 10;
  config.weight_support_scale = 1.0;
  config.weight_support_held_out_episodes = 0;  // this scale, not one chosen on held-out data
  const auto near_and_far = [&](const TrainerConfig& variant, double* bandwidth) {
    const TrainingResult result = train(data, variant);
    EXPECT_TRUE(result.ok()) << result.message;
    *bandwidth = result.weights.trust_bandwidth;
    const Eigen::VectorXf& w = result.sample_weights;
    return std::make_pair(w.segment(per_episode, per_episode), w(2 * per_episode));
  };
  double segments_bandwidth = 0.0, states_bandwidth = 0.0;
  const auto [near, far] = near_and_far(config, &segments_bandwidth);
  std::printf("  segments: bandwidth %.4f, near samples' mean weight %.3f, far %.3f\n",
              segments_bandwidth, near.mean(), far);
  EXPECT_LT(near.mean(), 0.75f * far);
  config.weight_support_segments = 1;  // leave one state out
  const auto [near_by_state, far_by_state] = near_and_far(config, &states_bandwidth);
  for (int k = 0; k < per_episode; ++k)
    EXPECT_NEAR(near_by_state(k), far_by_state, 1e-3 * far_by_state) << "near sample " << k;
  // in normalised units; the ratio of the two is the scale's independent part: segments of 12
  // states leave gaps of up to 12 steps, neighbours in time one step
  std::printf("  states: bandwidth %.4f\n", states_bandwidth);
  EXPECT_GT(segments_bandwidth, 5.0 * states_bandwidth);
  config.weight_support_segments = 0;
  EXPECT_EQ(train(data, config).message,
            "invalid training config: weight_support_segments must be >= 1");
}

TEST(Trainer, SameSeedGivesTheSameModelFileByteForByte) {
  const SyntheticProblem problem = small_problem(3);
  TrainerConfig config = TrainerConfig::quick();
  config.vae_steps = 100;
  config.policy_steps = 200;
  config.seed = 11;
  const std::string first = serialize_model(train(problem.dataset, config).model);
  const std::string second = serialize_model(train(problem.dataset, config).model);
  EXPECT_EQ(first, second);
  config.seed = 12;
  EXPECT_NE(first, serialize_model(train(problem.dataset, config).model));
}

TEST(Trainer, TheModelIsTheSameForAnyThreadCount) {
  const SyntheticProblem problem = small_problem(3);
  TrainerConfig config = TrainerConfig::quick();
  config.vae_hidden = {160, 96};  // several product chunks along rows and columns
  config.policy_hidden = {160, 96};
  config.vae_steps = 60;
  config.policy_steps = 80;
  config.seed = 5;
  config.threads = 2;
  const Model two = train(problem.dataset, config).model;
  // the same chunks on three threads, claimed in another order
  config.threads = 3;
  const Model three = train(problem.dataset, config).model;
  ASSERT_GT(two.policy_parameters.size(), 0);
  EXPECT_EQ(two.policy_parameters, three.policy_parameters);
  EXPECT_EQ(two.expert_vae_parameters, three.expert_vae_parameters);
  EXPECT_EQ(two.suboptimal_vae_parameters, three.suboptimal_vae_parameters);
  // and twice on two threads, byte for byte
  config.threads = 2;
  EXPECT_EQ(serialize_model(train(problem.dataset, config).model), serialize_model(two));
  // the density models train side by side, one per thread with serial products: the same
  // models as on one thread
  config.threads = 1;
  const Model one = train(problem.dataset, config).model;
  EXPECT_EQ(one.expert_vae_parameters, two.expert_vae_parameters);
  EXPECT_EQ(one.suboptimal_vae_parameters, two.suboptimal_vae_parameters);
  // with the blocked AVX2 / AVX-512 products (core/gemm.h) a product's bits do not depend on
  // its chunks at all, so the policy is the same on one thread too
  if (gemm_kernel() != GemmKernel::kEigen) {
    EXPECT_EQ(one.policy_parameters, two.policy_parameters) << gemm_kernel_name(gemm_kernel());
  }
  config.threads = -1;
  EXPECT_EQ(config.validate(),
            "threads must be >= 0 (0 = the cores available to the process; got -1)");
}

// the weights phase's cost is samples x L; a budget lowers L (never below 8) and says so
TEST(Trainer, WeightEvaluationBudgetBoundsTheImportanceSamples) {
  const SyntheticProblem problem = small_problem(3);
  TrainerConfig config = TrainerConfig::quick();
  config.vae_steps = 50;
  config.policy_steps = 50;
  const auto samples_used = [&](const TrainerConfig& c) {
    std::vector<Progress> reports;
    const TrainingResult result =
        train(problem.dataset, c, [&](const Progress& p) { reports.push_back(p); });
    EXPECT_TRUE(result.ok()) << result.message;
    for (const Progress& report : reports) {
      if (report.phase != kPhaseWeights)
        continue;
      for (const auto& [name, value] : report.losses) {
        if (name == "importance_samples")
          return value;
      }
    }
    return -1.0;
  };
  const double size = static_cast<double>(problem.dataset.size());
  config.stable_weight_samples = 64;
  EXPECT_EQ(samples_used(config), 64.0);
  config.weight_evaluation_budget = static_cast<int>(20 * size);
  EXPECT_EQ(samples_used(config), 20.0);
  config.weight_evaluation_budget = 1;
  EXPECT_EQ(samples_used(config), 8.0);
  config.weight_evaluation_budget = -5;
  EXPECT_EQ(config.validate(), "weight_evaluation_budget must be >= 0 (0 = no bound; got -5)");
}

TEST(Trainer, ReportsProgressForEveryPhase) {
  const SyntheticProblem problem = small_problem(3);
  TrainerConfig config = TrainerConfig::quick();
  config.vae_steps = 50;
  config.policy_steps = 60;
  config.progress_interval = 25;
  config.weight_support_held_out_episodes = 1000;  // with the held-out check's phase
  std::vector<Progress> reports;
  const TrainingResult result =
      train(problem.dataset, config, [&](const Progress& p) { reports.push_back(p); });
  ASSERT_TRUE(result.ok()) << result.message;
  std::map<std::string, std::vector<std::int64_t>> steps;
  for (const auto& report : reports)
    steps[report.phase].push_back(report.step);
  EXPECT_EQ(steps[kPhaseSuboptimalVae], (std::vector<std::int64_t>{25, 50}));
  EXPECT_EQ(steps[kPhaseExpertVae], (std::vector<std::int64_t>{25, 50}));
  // the trust region's scale is chosen on held-out demonstrations: P* once more
  EXPECT_EQ(steps[kPhaseValidationVae], (std::vector<std::int64_t>{25, 50}));
  EXPECT_EQ(steps[kPhaseWeights], (std::vector<std::int64_t>{1}));
  EXPECT_EQ(steps[kPhasePolicy], (std::vector<std::int64_t>{25, 50, 60}));
  EXPECT_EQ(reports.back().total, 60);
  ASSERT_FALSE(reports.front().losses.empty());
  EXPECT_EQ(reports.front().losses.front().first, "elbo");
  EXPECT_EQ(result.phases.size(), 5u);
  EXPECT_GT(result.weights.count, 0);
  // each report carries its phase's own time, so a phase's ETA (progress_reporter.h) does not
  // depend on the other phase reporting in between
  std::map<std::string, double> phase_seconds;
  for (const auto& report : reports) {
    EXPECT_GE(report.phase_seconds, phase_seconds[report.phase]) << report.phase;
    EXPECT_LE(report.phase_seconds, report.elapsed_seconds) << report.phase;
    phase_seconds[report.phase] = report.phase_seconds;
    if (report.step < report.total) {
      EXPECT_GT(phase_eta_seconds(report), 0.0) << report.phase << " step " << report.step;
    }
  }
  // every metric of the model once (the weights phase and the weight statistics both have
  // separation_auc)
  std::set<std::string> names;
  for (const auto& [name, value] : result.model.metrics)
    EXPECT_TRUE(names.insert(name).second) << "metric " << name << " twice";
  EXPECT_EQ(names.count("weights/separation_auc"), 1u);
}

TEST(Trainer, CancellationStopsWithoutAModel) {
  const SyntheticProblem problem = small_problem(3);
  TrainerConfig config = TrainerConfig::quick();
  std::atomic<bool> cancel{false};
  const TrainingResult result = train(
      problem.dataset, config,
      [&](const Progress& p) {
        if (p.phase == kPhaseExpertVae)
          cancel = true;
      },
      &cancel);
  EXPECT_EQ(result.status, TrainingStatus::kCancelled);
  EXPECT_EQ(result.message.rfind("training cancelled in phase vae_expert at step", 0), 0u)
      << result.message;
  EXPECT_EQ(result.model.policy_parameters.size(), 0);

  // two threads: both density models train at once, and both stop
  config.threads = 2;
  cancel = false;
  std::set<std::string> phases_after_cancel;
  const TrainingResult both = train(
      problem.dataset, config,
      [&](const Progress& p) {
        if (cancel)
          phases_after_cancel.insert(p.phase);
        if (p.phase == kPhaseExpertVae && p.step >= 100)
          cancel = true;
      },
      &cancel);
  EXPECT_EQ(both.status, TrainingStatus::kCancelled);
  EXPECT_EQ(both.message.rfind("training cancelled in phase vae_", 0), 0u) << both.message;
  EXPECT_EQ(phases_after_cancel.count(kPhaseWeights), 0u);
  EXPECT_EQ(both.model.policy_parameters.size(), 0);
}

TEST(Trainer, DivergenceIsDetectedAndNamed) {
  // the reference per-sample mode with an absurd learning rate and lambda blows up
  const SyntheticProblem problem = small_problem(3);
  TrainerConfig config = TrainerConfig::quick();
  config.algorithm = Algorithm::kBcAll;
  config.policy_learning_rate = 1e30;
  config.policy_weight_decay = 1e30;
  const TrainingResult result = train(problem.dataset, config);
  EXPECT_EQ(result.status, TrainingStatus::kDiverged);
  EXPECT_NE(result.message.find("training diverged: loss is"), std::string::npos) << result.message;
  EXPECT_NE(result.message.find("in phase policy"), std::string::npos) << result.message;
}

TEST(Trainer, RejectsBadConfigAndBadDataWithClearMessages) {
  const SyntheticProblem problem = small_problem(3);
  TrainerConfig config = TrainerConfig::quick();
  config.policy_batch_size = 0;
  TrainingResult result = train(problem.dataset, config);
  EXPECT_EQ(result.status, TrainingStatus::kInvalidConfig);
  EXPECT_EQ(result.message, "invalid training config: policy_batch_size must be > 0 (got 0)");

  Dataset no_rewards = problem.dataset;
  no_rewards.rewards.clear();
  config = TrainerConfig::quick();
  config.algorithm = Algorithm::kBcTop;
  result = train(no_rewards, config);
  EXPECT_EQ(result.status, TrainingStatus::kInvalidData);
  EXPECT_EQ(result.message,
            "invalid dataset:\n  bc_top ranks episodes by return and the dataset has no rewards");

  Dataset demos_only = problem.dataset;
  for (auto& source : demos_only.sources)
    source = Source::kDemonstration;
  config.algorithm = Algorithm::kAdr;
  result = train(demos_only, config);
  EXPECT_EQ(result.status, TrainingStatus::kInvalidData);
  EXPECT_EQ(result.message,
            "invalid dataset:\n  adr needs suboptimal (auxiliary) samples to fit P^, and there "
            "are none");
}

TEST(TrainerConfig, KeyValuesRoundTripAndNameBadKeys) {
  TrainerConfig config = TrainerConfig::reference();
  config.seed = 42;
  TrainerConfig copy;
  EXPECT_EQ(copy.apply(config.to_key_values()), "");
  EXPECT_EQ(copy.to_key_values(), config.to_key_values());
  EXPECT_EQ(copy.set("vae_hidden", "750,0"),
            "bad value '750,0' for training parameter 'vae_hidden'");
  EXPECT_EQ(copy.set("learning_rate", "1"), "unknown training parameter 'learning_rate'");
  EXPECT_EQ(copy.set("weight_mode", "best"),
            "bad value 'best' for training parameter 'weight_mode'");
  EXPECT_EQ(copy.set("policy_steps", "12x"),
            "bad value '12x' for training parameter 'policy_steps'");
  EXPECT_EQ(copy.policy_steps, 500000);
  EXPECT_EQ(copy.vae_hidden, (std::vector<int>{750, 750}));
}

TEST(TrainerConfig, EveryRegisteredAlgorithmHasOneNameThatParsesBack) {
  // the registry (core/trainer_algorithms.h) is the one list: names, the enum and the checks
  const std::vector<std::string>& names = algorithm_names();
  EXPECT_EQ(names, (std::vector<std::string>{"adr", "adr_no_ade", "bc_demo", "bc_all", "bc_top",
                                             "dwbc", "demodice"}));
  for (std::size_t k = 0; k < names.size(); ++k) {
    Algorithm parsed = Algorithm::kBcAll;
    ASSERT_TRUE(parse_algorithm(names[k], &parsed)) << names[k];
    EXPECT_EQ(static_cast<std::size_t>(parsed), k) << names[k];
    EXPECT_EQ(algorithm_name(parsed), names[k]);
    TrainerConfig config;
    EXPECT_EQ(config.set("algorithm", names[k]), "");
    EXPECT_EQ(config.algorithm, parsed);
    EXPECT_EQ(uses_density_models(parsed),
              parsed == Algorithm::kAdr || parsed == Algorithm::kAdrNoAde)
        << names[k];
  }
  Algorithm untouched = Algorithm::kDwbc;
  EXPECT_FALSE(parse_algorithm("bc", &untouched));
  EXPECT_EQ(untouched, Algorithm::kDwbc);
  // a value outside the registry is named as such and not trained
  const Algorithm unregistered = static_cast<Algorithm>(names.size());
  EXPECT_STREQ(algorithm_name(unregistered), "unknown");
  EXPECT_FALSE(uses_density_models(unregistered));
  TrainerConfig config = TrainerConfig::quick();
  config.algorithm = unregistered;
  const TrainingResult result = train(small_problem(3).dataset, config);
  EXPECT_EQ(result.status, TrainingStatus::kInvalidConfig);
  EXPECT_NE(result.message.find("is not registered"), std::string::npos) << result.message;
}

TEST(TrainerConfig, ReferencePresetKeepsThePapersBetaAndAConstantRate) {
  // the product default departs from the paper in both (README, "The default")
  EXPECT_EQ(TrainerConfig().vae_beta, 0.125);
  EXPECT_TRUE(TrainerConfig().policy_cosine_decay);
  EXPECT_EQ(TrainerConfig::reference().vae_beta, 0.5);
  EXPECT_FALSE(TrainerConfig::reference().policy_cosine_decay);
  TrainerConfig config;
  EXPECT_EQ(config.set("policy_cosine_decay", "false"), "");
  EXPECT_FALSE(config.policy_cosine_decay);
  EXPECT_EQ(config.set("policy_cosine_decay", "sometimes"),
            "bad value 'sometimes' for training parameter 'policy_cosine_decay'");
}

}  // namespace
}  // namespace adr_imitation::core
