// Latency and rate statistics of the control path with fixed storage (no allocation after
// construction).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace adr_imitation::serve {

/// Percentiles of a window of the most recent samples.
struct LatencySummary {
  std::uint64_t count = 0;                 ///< samples since start
  double p50 = 0.0, p99 = 0.0, max = 0.0;  ///< seconds, over the window
  double max_ever = 0.0;                   ///< seconds, since start
};

/// A ring buffer of the last `capacity` latencies.
class LatencyStatistics {
 public:
  explicit LatencyStatistics(std::size_t capacity = 4096);
  /// Records one latency (seconds). No allocation.
  void record(double seconds) noexcept;
  /// Percentiles of the window (sorts a preallocated copy; no allocation).
  LatencySummary summary() const noexcept;

 private:
  std::vector<double> window_;
  mutable std::vector<double> scratch_;
  std::size_t next_ = 0;
  std::uint64_t count_ = 0;
  double max_ever_ = 0.0;
};

/// Events per second between successive reads.
class RateMeter {
 public:
  void tick() noexcept { ++count_; }
  std::uint64_t count() const { return count_; }
  /// Events per second since the previous call (0 on the first call); `now` in seconds.
  double rate(double now) noexcept;

 private:
  std::uint64_t count_ = 0, last_count_ = 0;
  double last_time_ = -1.0;
  double last_rate_ = 0.0;
};

}  // namespace adr_imitation::serve
