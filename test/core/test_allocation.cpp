// The policy's single-sample act() must not touch the heap once constructed.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/core/trainer.h"

// Interposes the C allocator of the whole process (operator new, Eigen's aligned_malloc and
// every library call end up here) and counts calls, forwarding to glibc's implementation.
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {
std::atomic<long> allocations{0};
}

extern "C" {
void* malloc(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(pointer, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  return memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  *out = memalign(alignment, size);
  return *out == nullptr ? 12 /* ENOMEM */ : 0;
}
}

namespace adr_imitation::core {
namespace {

TEST(PolicyRuntime, ActPerformsNoHeapAllocation) {
  SyntheticProblemConfig problem_config;
  problem_config.suboptimal_episodes = 5;
  const SyntheticProblem problem = make_synthetic_problem(problem_config);
  TrainerConfig config = TrainerConfig::quick();
  config.algorithm = Algorithm::kBcAll;
  config.policy_hidden = {256, 256};
  config.policy_steps = 10;
  const TrainingResult result = train(problem.dataset, config);
  ASSERT_TRUE(result.ok()) << result.message;
  const PolicyRuntime runtime(result.model);
  Eigen::VectorXd observation = problem.test_states.col(0);
  Eigen::VectorXd action(runtime.action_dim());

  // the counter itself must see allocations: one std::vector proves the hook is live
  const long probe = allocations.load();
  {
    std::vector<int> live(100, 1);
    EXPECT_EQ(live[99], 1);
  }
  ASSERT_GT(allocations.load(), probe);

  const long before = allocations.load();
  for (int i = 0; i < 1000; ++i) {
    observation(0) = 0.001 * i;
    runtime.act(observation, action);
  }
  EXPECT_EQ(allocations.load() - before, 0);
  EXPECT_TRUE(action.allFinite());
}

}  // namespace
}  // namespace adr_imitation::core
