# Training config: every hyperparameter of the trainer. Used by
# `rosrun adr_imitation adr_train --config FILE` and by the trainer node (~config parameter;
# ~retrain's config_overrides win over it).
#
# Order of application: the preset, then every key of this file, then command-line `--set
# key=value` (or the service's overrides). Unknown keys are errors naming the key. Each
# commented line below shows the key with its value in the `default` preset; uncomment a line to
# change it. `rosrun adr_imitation adr_train --print-config [--preset NAME] [--config FILE]`
# prints the result.

# default   - the product's defaults (the values below): ADR without ADE, stable exponential
#             weights in a state-space trust region, 256x256 networks, 12000 VAE steps, 5000
#             policy steps. Measured on 105k transitions with 2 free cores (AVX-512): 35 s
#             with the default build (the two VAEs side by side 21 s, weights 9 s, policy
#             4 s). The VAE and policy phases have a fixed number of steps; only ingestion and
#             the weights phase grow with the data, about 9-10 s per 100k samples at L = 64
#             (weight_evaluation_budget bounds it)
# reference - the paper's hyperparameters: algorithm adr, weight_mode reference_batch_mean,
#             adversarial_weight 1, vae_hidden 750,750, vae_batch_size 64, vae_steps 100000,
#             policy_batch_size 64, policy_steps 500000, policy_learning_rate 1e-4,
#             reference_weight_samples 1 (hours)
# quick     - small and fast for smoke tests: vae_hidden 64,64, vae_steps 600, policy_hidden
#             64,64, policy_steps 1500, batch sizes 128, stable_weight_samples 16, threads 1
preset: default

# --- what to train ---------------------------------------------------------------------------
# algorithm: adr_no_ade   # adr         - ADR: expert VAE (ELBO + ADE) and suboptimal VAE, density
                          #               weights, weighted regression of the policy
                          # adr_no_ade  - the same without ADE (lambda_adv = 0): the default,
                          #               6.5 points higher than adr on the benchmark's target
                          #               cells and 4-5x faster (docs/benchmark_history.md)
                          # bc_demo     - behaviour cloning on the demonstrations only
                          # bc_all      - behaviour cloning on demonstrations and suboptimal data
                          # bc_top      - behaviour cloning on the top `top_fraction` of episodes
                          #               by return (needs rewards: see the data spec's reward)
                          # dwbc        - discriminator-weighted BC (Xu et al. 2022), a
                          #               reward-free peer: a positive-unlabelled discriminator
                          #               weights the regression (docs/algorithm.md)
                          # demodice    - DemoDICE (Kim et al. 2022), a reward-free peer from
                          #               the DICE family: a discriminator's log ratio as the
                          #               reward, a value network, exponential weights
# weight_mode: stable_exponential   # how density ratios become regression weights (adr variants):
                          # stable_clipped       w = clip(log P* - log P^, 0, weight_clip),
                          #                      computed once, normalised to mean 1
                          # stable_exponential   w = exp((log P* - log P^) / weight_temperature),
                          #                      self-normalised, bounded by weight_clip (the
                          #                      default: best ADR mode of the benchmark table)
                          # reference_batch_mean loss = weight_lambda * mean(log P^ - log P*) * MSE
                          #                      per batch (the paper's form (a))
                          # reference_per_sample loss = sum weight_lambda * w_i |pi(s_i) - a_i|^2
                          #                      per batch (the paper's form (b))
# seed: 0                 # every random draw (init, batches, noise); same seed + data
                          # + build = same model
# threads: 0              # threads of the batched products; 0 = the cores available to the
                          # process (affinity, cgroup quota). With 2 or more, products are
                          # cut into fixed chunks: the model is the same for any count >= 2,
                          # and a thread descheduled by another process delays one chunk only

# --- density models (both conditional VAEs) ---------------------------------------------------
# vae_hidden: 256,256     # hidden layer widths (a YAML list [256, 256] works too)
# vae_latent_dim: 0       # latent size; 0 = 2 * action dimension
# vae_beta: 0.125         # weight of the KL term in the ELBO; also sets the density's decoder
                          # sigma = sqrt(beta / 4) (the paper: 0.5)
# vae_learning_rate: 0.001
# vae_batch_size: 256
# vae_steps: 12000        # optimiser steps of each VAE (3000/6000/12000/24000 scored
                          # 78.4/81.7/83.1/75.3 on the target cells; 24000 overfits the reacher)
# vae_log_std_min: -4     # clamp of the decoder's log standard deviation
# vae_log_std_max: 15

# --- adversarial density estimation (expert VAE) ----------------------------------------------
# adversarial_weight: 0.01  # lambda_adv of algorithm adr (adr_no_ade ignores it; 0 disables
                          # ADE). The paper (and
                          # the reference preset) use 1; 1 also pushes P* down on the
                          # expert-quality part of D^ and ruins the weights (README, "ADE
                          # strength")
# ade_samples: 10         # importance samples L inside the ADE term

# --- weights ----------------------------------------------------------------------------------
# reference_weight_samples: 1   # importance samples of the reference modes (every batch)
# stable_weight_samples: 64     # importance samples of the stable modes (computed once)
# weight_evaluation_budget: 0   # bound on the weights phase, whose cost is samples x L: L
                          # becomes min(stable_weight_samples, budget / samples), at least 8
                          # (0 = no bound). 2000000 gave L = 19 on 105k samples: 8.5 s instead
                          # of 16 s, separation AUC 0.804 instead of 0.805
# weight_baseline_actions: 0   # K actions drawn from P^(.|s) give each state a baseline the
                          # stable weights are measured against (0 = off)
# weight_floor: 0         # added to every stable weight before the mean normalisation, so that
                          # samples the density ratio rejects keep a small share
# weight_support_scale: 2 # trust region of the density ratio in state space (0 = off): weights
                          # are blended towards 1 (plain BC) far from every demonstration state,
                          # bandwidth = this * the 90th percentile of the demonstration states'
                          # distances to the nearest state of another demonstration episode.
                          # The ratio's weights are normalised to mean 1 inside the region
                          # (each sample counted with its trust), not over the whole dataset.
                          # It fixed ADR on the pendulum; larger values trust the ratio further
                          # (better on the cartpole and the reacher, docs/benchmark_history.md);
                          # set 0 where P* extrapolates well from sparse demonstrations (the
                          # synthetic problem)
# weight_support_segments: 5 # with a single demonstration episode, the spread above is
                          # measured between this many contiguous segments of it (1 = between
                          # neighbours in time, which makes the region vanish with the step)
# weight_support_held_out_episodes: 1 # with at most this many demonstration episodes, choose
                          # the region's scale (0.25 ... 2) on held-out demonstrations (P*
                          # trained once more on the other half of the demonstration episodes
                          # or segments: one more VAE training; 0 = never). Otherwise, and
                          # with fewer than 8 demonstration samples on either side,
                          # weight_support_scale is used. It helped with one demonstration and
                          # hurt with five (docs/evaluation.md)
# weighted_sampling: true # stable modes: policy batches drawn in proportion to the weights and
                          # regressed unweighted (same objective in expectation; the heavy
                          # samples fill the batch instead of a few rows of it). false = uniform
                          # batches with weighted losses (the reference preset)
# weight_lambda: 1        # lambda of the reference modes
# weight_clip: 10         # stable modes: upper bound of the regression weights (mean 1, >= 1):
                          # no sample weighs more than 10 times the average; the summary's
                          # "clipped high" is the share of samples at it
# weight_temperature: 1   # T of stable_exponential; 0 = chosen on held-out demonstrations
                          # among 1, 2, 4, 8 (one more VAE training)
# weight_ratio_exponent: 1  # beta of log P* - beta log P^ (1 = ADR's ratio, 0 = P* alone)
# weight_demonstration_median: true  # every demonstration sample weighs the median of the
                          # demonstrations' ratio weights: the ratio then weights the
                          # auxiliary data, and an imperfect demonstrator's mistakes (the
                          # largest ratios) cannot collect the demonstrations' weight

# --- policy -----------------------------------------------------------------------------------
# policy_hidden: 256,256
# policy_learning_rate: 0.001
# policy_batch_size: 256
# policy_steps: 5000
# policy_weight_decay: 0  # L2 added to the gradient (Adam weight decay)
# policy_cosine_decay: true  # anneal the learning rate to 0 along a half cosine (false:
                          # constant)

# --- baselines --------------------------------------------------------------------------------
# top_fraction: 0.2       # share of episodes (by return) kept by bc_top
# dwbc_alpha: 7.5         # dwbc: weight of the demonstrations' regression (> 1 + dwbc_eta / 0.09)
# dwbc_eta: 0.1           # dwbc: class prior, the share of the data taken for expert-like
# dwbc_hidden: [256, 256] # dwbc: the discriminator's hidden layers
# dwbc_learning_rate: 0.001
# demodice_alpha: 0.05    # demodice: KL penalty towards the dataset's distribution (>= 0)
# demodice_gamma: 0.99    # demodice: discount, in (0, 1)
# demodice_gradient_penalty: 10  # demodice: the discriminator's gradient penalty (0 = none)
# demodice_steps: 5000    # demodice: steps of its discriminator and value networks
# demodice_hidden: [256, 256]  # demodice: hidden layers of both networks
# demodice_learning_rate: 0.0003

# --- normalisation ----------------------------------------------------------------------------
# action_margin: 0.05     # the data's action range is widened by this share before it is mapped
                          # to [-1, 1]

# --- reporting --------------------------------------------------------------------------------
# progress_interval: 100  # steps between progress reports and loss-history rows (metrics CSVs)
