// Throughput of the learning core's hot loops at the reference sizes (state 11, action 3, VAE
// hidden 750 / latent 6, policy 256-256, batch 256), and act() latency. The phases are those of
// the paper's PyTorch implementation, so a PyTorch timing of the same steps compares line by
// line.
//   adr_core_benchmark [--threads N] [--batch B] [--steps N] [--ade-steps N]
//                      [--share-rounds N] [--share-only 1]
#include <dlfcn.h>
#include <immintrin.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "adr_imitation/core/adam.h"
#include "adr_imitation/core/gemm.h"
#include "adr_imitation/core/policy.h"
#include "adr_imitation/core/thread_pool.h"
#include "adr_imitation/core/threading.h"
#include "adr_imitation/core/vae.h"

using namespace adr_imitation::core;
using Matrix = Eigen::MatrixXf;
using Clock = std::chrono::steady_clock;

namespace {

// median step time after warm-up, as the torch reference reports it
double time_phase(const char* name, const std::function<void()>& step, int steps, int warmup) {
  for (int i = 0; i < warmup; ++i)
    step();
  std::vector<double> durations;
  for (int i = 0; i < steps; ++i) {
    const auto start = Clock::now();
    step();
    durations.push_back(std::chrono::duration<double>(Clock::now() - start).count());
  }
  std::sort(durations.begin(), durations.end());
  const double median = durations[durations.size() / 2];
  double mean = 0.0;
  for (double d : durations)
    mean += d / durations.size();
  std::printf(
      "%s_steps_per_s: %.3f   (median %.3f ms/step; mean-based %.3f/s; best %.3f ms; %d steps)\n",
      name, 1.0 / median, 1000.0 * median, 1.0 / mean, 1000.0 * durations.front(), steps);
  std::fflush(stdout);
  return 1.0 / median;
}

void gather(const Matrix& pool, Rng& rng, int batch, Matrix& out) {
  out.resize(pool.rows(), batch);
  for (int k = 0; k < batch; ++k)
    out.col(k) = pool.col(rng.index(pool.cols()));
}

// Best time (s) of `repeats` calls of `product`, after 3 warm-up calls.
double best_seconds(int repeats, const std::function<void()>& product) {
  for (int i = 0; i < 3; ++i)
    product();
  double best = 1e30;
  for (int i = 0; i < repeats; ++i) {
    const auto start = Clock::now();
    product();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - start).count());
  }
  return best;
}

// Calls body(start, height) for one block of `rows` rows per thread of the product pool, in
// parallel.
template <typename Body>
void for_pool_rows(int rows, Body&& body) {
  ThreadPool& pool = product_pool();
  const int chunks = pool.threads();
  const int step = (rows + chunks - 1) / chunks;
  pool.parallel_for(chunks, [&](int chunk) {
    const int start = chunk * step;
    body(start, std::min(step, rows - start));
  });
}

// c[rows] = op(a)[rows] * op(b) through core::gemm, by row chunks on the product pool as the
// networks' products run (rows of op(a) are columns of a when it is transposed)
void adr_rows_product(int rows, int columns, int inner, const Matrix& a, bool transpose_a,
                      const Matrix& b, bool transpose_b, Matrix& c) {
  for_pool_rows(rows, [&](int start, int height) {
    const float* a_rows = a.data() + (transpose_a ? start * a.rows() : start);
    gemm(height, columns, inner, GemmOperand<float>{a_rows, a.rows(), transpose_a},
         GemmOperand<float>{b.data(), b.rows(), transpose_b}, c.data() + start, c.rows(), false);
  });
}

// best rate (GFLOP/s) of out = lhs * rhs at rows x inner x columns, as the networks run it
double gemm_rate(int rows, int inner, int columns, int repeats) {
  Rng rng(1);
  Matrix lhs(rows, inner), rhs(inner, columns), out(rows, columns);
  rng.fill_normal(lhs);
  rng.fill_normal(rhs);
  const double best = best_seconds(
      repeats, [&] { adr_rows_product(rows, columns, inner, lhs, false, rhs, false, out); });
  return 2.0 * rows * inner * columns / best / 1e9;
}

// OpenBLAS's cblas_sgemm, loaded at run time (Debian's libopenblas0, which PyTorch uses), so
// that the comparison needs no build dependency; null when the library is absent
struct OpenBlas {
  using Sgemm = void (*)(int order, int transa, int transb, int m, int n, int k, float alpha,
                         const float* a, int lda, const float* b, int ldb, float beta, float* c,
                         int ldc);
  using SetThreads = void (*)(int);
  Sgemm sgemm = nullptr;
  SetThreads set_threads = nullptr;
  std::string library;
  OpenBlas() {
    for (const char* name : {"libopenblas.so.0", "libopenblas.so"}) {
      if (void* handle = ::dlopen(name, RTLD_NOW | RTLD_LOCAL)) {
        sgemm = reinterpret_cast<Sgemm>(::dlsym(handle, "cblas_sgemm"));
        set_threads = reinterpret_cast<SetThreads>(::dlsym(handle, "openblas_set_num_threads"));
        library = name;
        return;
      }
    }
  }
};

// The library, loaded once for the whole run.
OpenBlas& openblas_library() {
  static OpenBlas library;
  return library;
}

// Best rate (GFLOP/s) of the three product shapes of one hidden layer's forward and backward
// pass (out = W x, dW = delta x^T, dx = W^T delta) at hidden x hidden x columns: as the
// networks run them (core::gemm's kernel, row chunks on the product pool), by Eigen's own
// product (the same chunks) and by OpenBLAS (its own threads, as many).
void compare_blas(int hidden, int columns, int threads) {
  OpenBlas& blas = openblas_library();
  if (blas.set_threads != nullptr)
    blas.set_threads(threads);
  Rng rng(2);
  Matrix weight(hidden, hidden), input(hidden, columns), out(hidden, columns);
  Matrix delta(hidden, columns), grad(hidden, hidden);
  rng.fill_normal(weight);
  rng.fill_normal(input);
  rng.fill_normal(delta);
  const double flop = 2.0 * hidden * hidden * columns;
  // CblasColMajor 102, CblasNoTrans 111, CblasTrans 112
  struct Shape {
    const char* name;
    std::function<void()> adr, eigen, openblas;
  };
  const Shape shapes[] = {
      {"W*x", [&] { adr_rows_product(hidden, columns, hidden, weight, false, input, false, out); },
       [&] {
         for_pool_rows(hidden, [&](int start, int height) {
           out.middleRows(start, height).noalias() = weight.middleRows(start, height) * input;
         });
       },
       [&] {
         blas.sgemm(102, 111, 111, hidden, columns, hidden, 1.0f, weight.data(), hidden,
                    input.data(), hidden, 0.0f, out.data(), hidden);
       }},
      {"delta*x^T",
       [&] { adr_rows_product(hidden, hidden, columns, delta, false, input, true, grad); },
       [&] {
         for_pool_rows(hidden, [&](int start, int height) {
           grad.middleRows(start, height).noalias() =
               delta.middleRows(start, height) * input.transpose();
         });
       },
       [&] {
         blas.sgemm(102, 111, 112, hidden, hidden, columns, 1.0f, delta.data(), hidden,
                    input.data(), hidden, 0.0f, grad.data(), hidden);
       }},
      {"W^T*delta",
       [&] { adr_rows_product(hidden, columns, hidden, weight, true, delta, false, out); },
       [&] {
         for_pool_rows(hidden, [&](int start, int height) {
           out.middleRows(start, height).noalias() =
               weight.middleCols(start, height).transpose() * delta;
         });
       },
       [&] {
         blas.sgemm(102, 112, 111, hidden, columns, hidden, 1.0f, weight.data(), hidden,
                    delta.data(), hidden, 0.0f, out.data(), hidden);
       }},
  };
  const int repeats = columns >= 2048 ? 10 : 30;
  for (const Shape& shape : shapes) {
    const double adr = flop / best_seconds(repeats, shape.adr) / 1e9;
    const double eigen = flop / best_seconds(repeats, shape.eigen) / 1e9;
    std::printf("blas_gemm_gflops: %-9s %dx%dx%d  adr(%s) %.1f  eigen %.1f", shape.name, hidden,
                hidden, columns, gemm_kernel_name(gemm_kernel()), adr, eigen);
    if (blas.sgemm != nullptr) {
      std::printf("  openblas %.1f  (%s, %d threads)\n",
                  flop / best_seconds(repeats, shape.openblas) / 1e9, blas.library.c_str(),
                  threads);
    } else {
      std::printf("  openblas unavailable (libopenblas.so.0 not found)\n");
    }
  }
  std::fflush(stdout);
}

// The float32 FMA peak of one core at one vector width: 12 independent chains of fused
// multiply-adds on registers only (each function compiled for its ISA alone and run only where
// the CPU has it), the best of 10 runs of 2M iterations. No product of that width can run
// faster. The two bodies differ only in the vector type and its intrinsics.
#define ADR_FMA_PEAK_BODY(Vector, set1, fmadd, add, first, lanes)                       \
  Vector chains[12];                                                                    \
  for (int j = 0; j < 12; ++j)                                                          \
    chains[j] = set1(static_cast<float>(j));                                            \
  const Vector x = set1(1.0000001f), y = set1(0.9999999f);                              \
  constexpr long kIterations = 2000000;                                                 \
  double best = 0.0;                                                                    \
  for (int run = 0; run < 10; ++run) {                                                  \
    const auto start = Clock::now();                                                    \
    for (long i = 0; i < kIterations; ++i) {                                            \
      for (int j = 0; j < 12; ++j)                                                      \
        chains[j] = fmadd(x, y, chains[j]);                                             \
    }                                                                                   \
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count(); \
    best = std::max(best, kIterations * 12.0 * 2.0 * (lanes) / seconds / 1e9);          \
  }                                                                                     \
  /* the chains' values leave the loop, so that it is not removed */                    \
  Vector sum = chains[0];                                                               \
  for (int j = 1; j < 12; ++j)                                                          \
    sum = add(sum, chains[j]);                                                          \
  volatile float sink = first(sum);                                                     \
  (void)sink;                                                                           \
  return best;

// 256-bit FMAs: the AVX2 product kernel's instructions
__attribute__((target("avx2,fma"))) double fma_peak_gflops_avx2() {
  ADR_FMA_PEAK_BODY(__m256, _mm256_set1_ps, _mm256_fmadd_ps, _mm256_add_ps, _mm256_cvtss_f32, 8)
}

// 512-bit FMAs: the AVX-512 product kernel's instructions
__attribute__((target("avx512f"))) double fma_peak_gflops_avx512() {
  ADR_FMA_PEAK_BODY(__m512, _mm512_set1_ps, _mm512_fmadd_ps, _mm512_add_ps, _mm512_cvtss_f32, 16)
}
#undef ADR_FMA_PEAK_BODY

// The peak of each ISA the product kernels dispatch to (0 where the CPU lacks it).
struct FmaPeaks {
  double avx2 = 0.0, avx512 = 0.0;
  /// the peak of the widest kernel this CPU runs: what a product's share is measured against
  double widest() const { return std::max(avx2, avx512); }
};

FmaPeaks fma_peaks() {
  FmaPeaks peaks;
  if (gemm_kernel_supported(GemmKernel::kAvx2))
    peaks.avx2 = fma_peak_gflops_avx2();
  if (gemm_kernel_supported(GemmKernel::kAvx512))
    peaks.avx512 = fma_peak_gflops_avx512();
  return peaks;
}

// Floating-point operations of one ELBO step with gradients (products only): each layer's
// forward product and weight gradient, and its input gradient but for the encoder's first layer
// (the data needs none). The decoder's first layer needs it (the latent's gradient).
double elbo_step_flop(int state_dim, int action_dim, int latent, int hidden, int batch) {
  auto layer = [&](double in, double out, int products) {
    return products * 2.0 * in * out * batch;
  };
  return layer(state_dim + action_dim, hidden, 2) + layer(hidden, hidden, 3) +
         layer(hidden, 2 * latent, 3) + layer(state_dim + latent, hidden, 3) +
         layer(hidden, hidden, 3) + layer(hidden, action_dim, 3);
}

// The ELBO step's product rate as a share of the best float32 product rate, both measured in
// the same rounds, one after the other: on a machine whose speed drifts (a VM whose host runs
// other work, a busy core) both move together within a round, so the share of each round is
// steadier than the ratio of two phases timed minutes apart. Per round: the median of 8 ELBO
// steps, then the best of 3 products of a hidden layer (W x at 750 x 750 by 256 and by 2560
// columns, by core::gemm as the networks run it and by OpenBLAS when present). Prints each
// round and the median share, and the median share with each round's best step (a best time
// against best times, as the products are measured).
void elbo_share(int rounds, int threads, const std::function<void()>& elbo_step, double flop) {
  OpenBlas& blas = openblas_library();
  if (blas.set_threads != nullptr)
    blas.set_threads(threads);
  Rng rng(3);
  Matrix weight(750, 750), input_256(750, 256), input_2560(750, 2560), out(750, 2560);
  rng.fill_normal(weight);
  rng.fill_normal(input_256);
  rng.fill_normal(input_2560);
  auto ours = [&](const Matrix& input) {
    return [&, in = &input] {
      adr_rows_product(750, in->cols(), 750, weight, false, *in, false, out);
    };
  };
  auto openblas = [&](const Matrix& input) {
    return [&, in = &input] {
      blas.sgemm(102, 111, 111, 750, in->cols(), 750, 1.0f, weight.data(), 750, in->data(), 750,
                 0.0f, out.data(), 750);
    };
  };
  for (int i = 0; i < 2; ++i)
    elbo_step();
  std::vector<double> shares, best_step_shares;
  for (int round = 0; round < rounds; ++round) {
    std::vector<double> steps;
    for (int i = 0; i < 8; ++i) {
      const auto start = Clock::now();
      elbo_step();
      steps.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    }
    std::sort(steps.begin(), steps.end());
    const double step_rate = flop / steps[steps.size() / 2] / 1e9;
    double best = 0.0;
    const char* best_name = "";
    auto consider = [&](const char* name, const Matrix& input,
                        const std::function<void()>& product) {
      const double rate = 2.0 * 750 * 750 * input.cols() / best_seconds(3, product) / 1e9;
      if (rate > best) {
        best = rate;
        best_name = name;
      }
    };
    consider("ours x256", input_256, ours(input_256));
    consider("ours x2560", input_2560, ours(input_2560));
    if (blas.sgemm != nullptr) {
      consider("openblas x256", input_256, openblas(input_256));
      consider("openblas x2560", input_2560, openblas(input_2560));
    }
    shares.push_back(step_rate / best);
    best_step_shares.push_back(flop / steps.front() / 1e9 / best);
    std::printf(
        "elbo_share_round: %d  step %.1f GFLOP/s (median; best %.1f)  best product %.1f GFLOP/s "
        "(%s)  %.3f (best step: %.3f)\n",
        round, step_rate, flop / steps.front() / 1e9, best, best_name, shares.back(),
        best_step_shares.back());
  }
  std::sort(shares.begin(), shares.end());
  std::sort(best_step_shares.begin(), best_step_shares.end());
  std::printf(
      "elbo_share: %.3f   (median of %d rounds; min %.3f, max %.3f; %.3f GFLOP per step; with "
      "each round's best step instead of its median step, like the products: %.3f)\n",
      shares[shares.size() / 2], rounds, shares.front(), shares.back(), flop / 1e9,
      best_step_shares[best_step_shares.size() / 2]);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2, batch = 256, steps = 100, ade_steps = 20, share_rounds = 15;
  bool share_only = false;
  const int state_dim = 11, action_dim = 3;
  if (argc > 1 && std::strcmp(argv[1], "--help") == 0) {
    std::printf(
        "usage: adr_core_benchmark [--threads N] [--batch B] [--steps N] [--ade-steps N]\n"
        "                          [--share-rounds N] [--share-only 1]\n"
        "Steps per second of the learning core's hot loops at the reference sizes, the best\n"
        "float32 product rate and act() latency (bench/torch_phases.py times the same in\n"
        "PyTorch; scripts/compare_torch.sh runs both), then the ELBO step's share of the best\n"
        "product rate in --share-rounds alternating rounds (0: none; --share-only 1: only\n"
        "that).\n");
    return 0;
  }
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const int value = std::atoi(argv[i + 1]);
    if (flag == "--threads")
      threads = value;
    else if (flag == "--batch")
      batch = value;
    else if (flag == "--steps")
      steps = value;
    else if (flag == "--ade-steps")
      ade_steps = value;
    else if (flag == "--share-rounds")
      share_rounds = value;
    else if (flag == "--share-only")
      share_only = value != 0;
    else {
      std::fprintf(stderr, "unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  configure_threads(threads);
  std::printf(
      "adr_core_benchmark  threads=%d  S=%d A=%d batch=%d latent=%d hidden=750/256  "
      "products: %s\n",
      product_pool().threads(), state_dim, action_dim, batch, 2 * action_dim,
      gemm_kernel_name(gemm_kernel()));

  Rng rng(0);
  Matrix pool_states(state_dim, 100000), pool_actions(action_dim, 100000);
  rng.fill_normal(pool_states);
  rng.fill_normal(pool_actions);
  pool_actions = pool_actions.array().tanh();

  VaeConfig vae_config;
  vae_config.state_dim = state_dim;
  vae_config.action_dim = action_dim;
  ConditionalVae<float> vae_good(vae_config), vae_bad(vae_config);
  vae_good.initialize(rng);
  vae_bad.initialize(rng);
  Adam<float> adam_good(vae_good.parameters().size(), {1e-3});
  Adam<float> adam_bad(vae_bad.parameters().size(), {1e-3});
  Policy<float> policy(policy_shape(state_dim, action_dim, {256, 256}));
  policy.initialize(rng);
  Adam<float> adam_policy(policy.parameters().size(), {1e-4});
  const int latent = vae_good.latent_dim();
  std::printf("params: vae=%ld actor=%ld\n", static_cast<long>(vae_good.parameters().size()),
              static_cast<long>(policy.parameters().size()));

  Matrix states, actions, other_states, other_actions, noise(latent, batch);
  Matrix noise_l10(latent, batch * 10), other_noise_l10(latent, batch * 10),
      noise_l1(latent, batch);
  Eigen::VectorXf log_p, log_q, weights(batch);

  const std::function<void()> elbo_step = [&] {
    gather(pool_states, rng, batch, states);
    gather(pool_actions, rng, batch, actions);
    rng.fill_normal(noise);
    vae_bad.elbo_gradient(states, actions, noise);
    adam_bad.step(vae_bad.parameters(), vae_bad.gradients());
  };
  const double elbo_flop =
      elbo_step_flop(state_dim, action_dim, latent, vae_config.hidden.front(), batch);
  if (share_only) {
    elbo_share(share_rounds, threads, elbo_step, elbo_flop);
    return 0;
  }
  time_phase("vae_train", elbo_step, steps, 5);

  time_phase(
      "ade",
      [&] {
        gather(pool_states, rng, batch, states);
        gather(pool_actions, rng, batch, actions);
        gather(pool_states, rng, batch, other_states);
        gather(pool_actions, rng, batch, other_actions);
        rng.fill_normal(noise_l10);
        rng.fill_normal(other_noise_l10);
        vae_good.zero_gradients();
        vae_good.ade(states, actions, noise_l10, other_states, other_actions, other_noise_l10, 10,
                     1.0, true);
        adam_good.step(vae_good.parameters(), vae_good.gradients());
      },
      ade_steps, 2);

  time_phase(
      "is_density_eval",
      [&] {
        gather(pool_states, rng, batch, states);
        gather(pool_actions, rng, batch, actions);
        rng.fill_normal(noise_l1);
        vae_good.log_density(states, actions, noise_l1, 1, log_p);
      },
      steps * 2, 5);

  time_phase(
      "is_density_eval_L10",
      [&] {
        gather(pool_states, rng, batch, states);
        gather(pool_actions, rng, batch, actions);
        rng.fill_normal(noise_l10);
        vae_good.log_density(states, actions, noise_l10, 10, log_p);
      },
      steps / 2, 5);

  // the reference modes: weights recomputed every batch with L = 1 on both models
  time_phase(
      "policy_train",
      [&] {
        gather(pool_states, rng, batch, states);
        gather(pool_actions, rng, batch, actions);
        rng.fill_normal(noise_l1);
        vae_bad.log_density(states, actions, noise_l1, 1, log_p);
        rng.fill_normal(noise_l1);
        vae_good.log_density(states, actions, noise_l1, 1, log_q);
        weights = log_p - log_q;
        policy.zero_gradients();
        policy.weighted_squared_error(states, actions, nullptr, weights.mean(), true);
        adam_policy.step(policy.parameters(), policy.gradients());
      },
      steps * 2, 5);

  // the stable modes: weights precomputed once, so a step is a per-sample weighted BC step
  Eigen::VectorXf pool_weights = Eigen::VectorXf::Ones(pool_states.cols());
  std::vector<long> indices(batch);
  time_phase(
      "policy_train_stable",
      [&] {
        states.resize(state_dim, batch);
        actions.resize(action_dim, batch);
        for (int k = 0; k < batch; ++k) {
          const long index = static_cast<long>(rng.index(pool_states.cols()));
          states.col(k) = pool_states.col(index);
          actions.col(k) = pool_actions.col(index);
          weights(k) = pool_weights(index);
        }
        policy.zero_gradients();
        policy.weighted_squared_error(states, actions, &weights, 1.0, true);
        adam_policy.step(policy.parameters(), policy.gradients());
      },
      steps * 4, 5);

  time_phase(
      "bc_actor_update_only",
      [&] {
        gather(pool_states, rng, batch, states);
        gather(pool_actions, rng, batch, actions);
        policy.zero_gradients();
        policy.weighted_squared_error(states, actions, nullptr, 1.0, true);
        adam_policy.step(policy.parameters(), policy.gradients());
      },
      steps * 4, 5);

  std::printf("gemm_gflops: 750x750x256 %.1f  750x750x2560 %.1f\n", gemm_rate(750, 750, 256, 30),
              gemm_rate(750, 750, 2560, 10));
  const FmaPeaks peaks = fma_peaks();
  std::printf(
      "fma_peak_gflops_per_core: %.1f   (the widest ISA the product kernels dispatch to here, "
      "FMA on registers only, one thread)\n",
      peaks.widest());
  std::printf("fma_peak_gflops_per_core_avx2: %.1f\n", peaks.avx2);
  if (peaks.avx512 > 0.0)
    std::printf("fma_peak_gflops_per_core_avx512: %.1f\n", peaks.avx512);
  else
    std::printf("fma_peak_gflops_per_core_avx512: n/a (no AVX-512F on this CPU)\n");
  std::fflush(stdout);
  compare_blas(750, 256, threads);
  compare_blas(750, 2560, threads);
  if (share_rounds > 0)
    elbo_share(share_rounds, threads, elbo_step, elbo_flop);

  // single-sample act() latency
  std::vector<float> state(state_dim), action(action_dim);
  std::vector<double> latencies;
  for (int i = 0; i < 20000; ++i) {
    for (int j = 0; j < state_dim; ++j)
      state[j] = pool_states(j, i);
    const auto start = Clock::now();
    policy.act(state.data(), action.data());
    latencies.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
  }
  std::sort(latencies.begin(), latencies.end());
  std::printf("act_latency_us: median %.3f  p99 %.3f  (policy %d-256-256-%d, 20000 calls)\n",
              latencies[latencies.size() / 2], latencies[latencies.size() * 99 / 100], state_dim,
              action_dim);
  return 0;
}
