#include "adr_imitation/core/thread_pool.h"

#include <sched.h>
#include <xmmintrin.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <string>

#include "adr_imitation/core/threading.h"

namespace adr_imitation::core {

namespace {

// Spins for at most ~20 us while `waiting()` holds: products follow each other closely, and a
// futex sleep and wake costs more than that; longer spins would take CPU from other processes.
template <typename Waiting>
void spin_while(Waiting&& waiting) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::microseconds(20);
  for (int i = 0; waiting(); ++i) {
    _mm_pause();
    if ((i & 63) == 63 && std::chrono::steady_clock::now() > end)
      return;
  }
}

}  // namespace

ThreadPool::ThreadPool(int threads) {
  for (int i = 1; i < threads; ++i)
    workers_.emplace_back([this] { work(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& worker : workers_)
    worker.join();
}

int ThreadPool::claim(std::uint32_t generation, int count) {
  std::uint64_t cursor = cursor_.load(std::memory_order_acquire);
  for (;;) {
    const auto job = static_cast<std::uint32_t>(cursor >> 32);
    const auto next = static_cast<int>(cursor & 0xffffffffu);
    // `count` is the job's own chunk count, copied with its body: count_ may already hold the
    // next job's while the cursor still shows this one (run() sets count_ before the cursor),
    // and a larger count would let a late worker claim a chunk past this job's end
    if (job != generation || next >= count)
      return -1;
    if (cursor_.compare_exchange_weak(cursor, cursor + 1, std::memory_order_acq_rel))
      return next;
  }
}

void ThreadPool::finish_chunk() {
  if (remaining_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
    std::lock_guard<std::mutex> lock(mutex_);
    done_.notify_one();
  }
}

void ThreadPool::run(int count, Trampoline trampoline, void* body) {
  std::uint32_t generation = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    trampoline_ = trampoline;
    body_ = body;
    count_ = count;
    remaining_.store(count, std::memory_order_relaxed);
    generation = generation_.load(std::memory_order_relaxed) + 1;
    cursor_.store(static_cast<std::uint64_t>(generation) << 32, std::memory_order_release);
    generation_.store(generation, std::memory_order_release);
  }
  wake_.notify_all();
  for (int chunk = claim(generation, count); chunk >= 0; chunk = claim(generation, count)) {
    trampoline(body, chunk);
    finish_chunk();
  }
  // the chunks other threads are still computing: spin briefly, then sleep
  spin_while([&] { return remaining_.load(std::memory_order_acquire) > 0; });
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return remaining_.load(std::memory_order_acquire) == 0; });
}

void ThreadPool::work() {
  flush_denormals_in_this_thread();  // as the trainer's own thread (see threading.h)
  std::uint32_t seen = 0;
  for (;;) {
    // a new job: spin briefly, then sleep
    spin_while([&] { return generation_.load(std::memory_order_acquire) == seen; });
    Trampoline trampoline = nullptr;
    void* body = nullptr;
    std::uint32_t generation = 0;
    int count = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock,
                 [&] { return stop_ || generation_.load(std::memory_order_acquire) != seen; });
      if (stop_)
        return;
      generation = generation_.load(std::memory_order_acquire);
      trampoline = trampoline_;
      body = body_;
      count = count_;
    }
    seen = generation;
    for (int chunk = claim(generation, count); chunk >= 0; chunk = claim(generation, count)) {
      trampoline(body, chunk);
      finish_chunk();
    }
  }
}

namespace {
std::unique_ptr<ThreadPool>& pool_instance() {
  static std::unique_ptr<ThreadPool> pool = std::make_unique<ThreadPool>(1);
  return pool;
}

// cgroup CPU quota in cores (0 when none)
double cgroup_quota() {
  std::ifstream v2("/sys/fs/cgroup/cpu.max");
  std::string quota;
  double period = 0.0;
  if (v2 >> quota >> period) {
    if (quota != "max" && period > 0.0)
      return std::stod(quota) / period;
    return 0.0;
  }
  std::ifstream v1_quota("/sys/fs/cgroup/cpu/cpu.cfs_quota_us");
  std::ifstream v1_period("/sys/fs/cgroup/cpu/cpu.cfs_period_us");
  double q = 0.0;
  if (v1_quota >> q && v1_period >> period && q > 0.0 && period > 0.0)
    return q / period;
  return 0.0;
}
}  // namespace

ThreadPool& product_pool() {
  return *pool_instance();
}

void resize_product_pool(int threads) {
  std::unique_ptr<ThreadPool>& pool = pool_instance();
  if (pool->threads() != threads)
    pool = std::make_unique<ThreadPool>(std::max(1, threads));
}

int available_cores() {
  int cores = 0;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0)
    cores = CPU_COUNT(&set);
  if (cores <= 0)
    cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const double quota = cgroup_quota();
  if (quota > 0.0)
    cores = std::min(cores, std::max(1, static_cast<int>(std::floor(quota + 1e-9))));
  return std::max(1, cores);
}

}  // namespace adr_imitation::core
