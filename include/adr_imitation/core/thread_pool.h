// The threads of the training's batched products. Eigen's own parallel products (OpenMP) split
// a product statically between threads and busy-wait for each other's packed panels: when one
// thread is descheduled by another process (a robot's computer is always shared), the others
// spin for its whole time slice, and two threads ran ten times slower than one. This pool
// instead cuts every product into fixed chunks that idle threads claim one at a time, and its
// threads sleep (after a short spin) when there is nothing to claim. A late or descheduled
// thread therefore holds up at most the chunk it is computing. The chunk boundaries are fixed
// by the shapes alone, so the results do not depend on which thread computed which chunk, nor
// on the thread count (with the AVX2 / AVX-512 products of core/gemm.h at all; with Eigen's
// from two threads on, since one thread does not cut the products).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace adr_imitation::core {

class ThreadPool {
 public:
  /// `threads` >= 1 in all, the calling thread included (threads - 1 workers are started).
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  /// Runs body(i) for every i in [0, count) and returns when all are done; the calling thread
  /// takes part. Callable from any thread: while one call runs, calls from other threads run
  /// their chunks serially on their own thread (same chunks, same results).
  template <typename Body>
  void parallel_for(int count, Body&& body) {
    if (count <= 1 || workers_.empty() || busy_.exchange(true, std::memory_order_acquire)) {
      for (int i = 0; i < count; ++i)
        body(i);
      return;
    }
    run(count, &invoke<Body>, &body);
    busy_.store(false, std::memory_order_release);
  }

 private:
  using Trampoline = void (*)(void* body, int index);
  template <typename Body>
  static void invoke(void* body, int index) {
    (*static_cast<std::remove_reference_t<Body>*>(body))(index);
  }
  void run(int count, Trampoline trampoline, void* body);
  void work();
  // claims the next chunk of job `generation` (of `count` chunks); -1 when none is left or
  // the job is over
  int claim(std::uint32_t generation, int count);
  void finish_chunk();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  bool stop_ = false;
  // the current job
  Trampoline trampoline_ = nullptr;
  void* body_ = nullptr;
  int count_ = 0;
  std::atomic<std::uint32_t> generation_{0};
  std::atomic<std::uint64_t> cursor_{0};  // generation << 32 | next chunk
  std::atomic<int> remaining_{0};         // chunks not finished yet
  std::atomic<bool> busy_{false};         // a parallel_for is running
};

/// The pool of the batched products (Mlp forward/backward): one per process, resized by
/// configure_threads(). Defaults to one thread.
ThreadPool& product_pool();
/// Replaces the product pool by one of `threads` threads (no-op when it has that many). Not
/// while a product runs.
void resize_product_pool(int threads);

/// The number of cores this process may run on: its CPU affinity mask, capped by a cgroup CPU
/// quota (cgroup v2 cpu.max or v1 cfs_quota_us) when one is set; at least 1.
int available_cores();

}  // namespace adr_imitation::core
