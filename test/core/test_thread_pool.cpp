// The product pool: every chunk runs exactly once, calls from several threads at once are safe,
// a product gives the same bits with any thread count (from two on with Eigen's product), and
// the available cores are counted.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "adr_imitation/core/gemm.h"
#include "adr_imitation/core/mlp.h"
#include "adr_imitation/core/thread_pool.h"
#include "adr_imitation/core/threading.h"

namespace adr_imitation::core {
namespace {

TEST(ThreadPool, EveryChunkRunsExactlyOnce) {
  for (int threads : {1, 2, 4}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (int count : {0, 1, 2, 7, 64, 1000}) {
      std::vector<std::atomic<int>> runs(count);
      pool.parallel_for(count, [&](int i) { runs[i].fetch_add(1); });
      for (int i = 0; i < count; ++i)
        ASSERT_EQ(runs[i].load(), 1) << "chunk " << i << " of " << count << ", " << threads;
    }
  }
}

TEST(ThreadPool, CallsFromSeveralThreadsAtOnceAllComplete) {
  ThreadPool pool(2);
  std::atomic<long> total{0};
  std::vector<std::thread> callers;
  for (int t = 0; t < 3; ++t) {
    callers.emplace_back([&] {
      for (int round = 0; round < 200; ++round)
        pool.parallel_for(8, [&](int i) { total.fetch_add(i + 1); });
    });
  }
  for (auto& caller : callers)
    caller.join();
  EXPECT_EQ(total.load(), 3L * 200 * 36);
}

// Eigen's product: the same bits from two threads on (fixed chunks); the blocked AVX2 /
// AVX-512 kernels (core/gemm.h): the same bits for every thread count, one included
TEST(ThreadPool, AProductGivesTheSameBitsWithAnyThreadCount) {
  MlpShape shape;
  shape.sizes = {40, 200, 130, 3};
  Mlp<float> net(shape);
  Eigen::VectorXf parameters(shape.parameter_count()), gradients(shape.parameter_count());
  Eigen::MatrixXf input = Eigen::MatrixXf::Random(40, 300);
  const GemmKernel initial = gemm_kernel();
  for (GemmKernel kernel : {GemmKernel::kEigen, GemmKernel::kAvx2, GemmKernel::kAvx512}) {
    if (!set_gemm_kernel(kernel))
      continue;  // this CPU cannot run it
    Eigen::VectorXf first_gradients;
    Eigen::MatrixXf first_output;
    const std::vector<int> thread_counts =
        kernel == GemmKernel::kEigen ? std::vector<int>{2, 3, 4} : std::vector<int>{1, 2, 3, 4};
    for (int threads : thread_counts) {
      configure_threads(threads);
      for (Eigen::Index i = 0; i < parameters.size(); ++i)
        parameters(i) = 0.01f * static_cast<float>((i * 7919) % 200 - 100);
      gradients.setZero();
      net.bind(parameters.data(), gradients.data());
      const Eigen::MatrixXf output = net.forward(input);
      Eigen::MatrixXf input_gradient;
      net.backward(Eigen::MatrixXf::Ones(output.rows(), output.cols()), &input_gradient);
      if (threads == thread_counts.front()) {
        first_output = output;
        first_gradients = gradients;
        continue;
      }
      EXPECT_EQ(output, first_output) << gemm_kernel_name(kernel) << ", " << threads << " threads";
      EXPECT_EQ(gradients, first_gradients)
          << gemm_kernel_name(kernel) << ", " << threads << " threads";
    }
  }
  set_gemm_kernel(initial);
  configure_threads(1);
}

TEST(ThreadPool, AvailableCoresAreWithinTheMachine) {
  const int cores = available_cores();
  EXPECT_GE(cores, 1);
  EXPECT_LE(cores, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
}

// Jobs of alternating sizes back to back, as a trainer's products alternate: a worker still
// in the previous job must never claim a chunk past that job's end once the next, larger job
// is being set up (it would run a finished job's body again: a hang or a crash).
TEST(ThreadPool, BackToBackJobsOfAlternatingSizesRunEachChunkOnce) {
  ThreadPool pool(3);
  long past_the_end = 0;
  for (long iteration = 0; iteration < 300000; ++iteration) {
    const int count = iteration % 3 == 0 ? 2 : (iteration % 3 == 1 ? 9 : 5);
    std::atomic<int> done{0};
    std::atomic<long> beyond{0};
    pool.parallel_for(count, [&](int chunk) {
      if (chunk >= count)
        beyond.fetch_add(1, std::memory_order_relaxed);
      done.fetch_add(1, std::memory_order_relaxed);
    });
    past_the_end += beyond.load();
    ASSERT_EQ(done.load(), count) << "iteration " << iteration;
  }
  EXPECT_EQ(past_the_end, 0);
}

}  // namespace
}  // namespace adr_imitation::core
