#include "adr_imitation/serve/statistics.h"

#include <algorithm>

namespace adr_imitation::serve {

LatencyStatistics::LatencyStatistics(std::size_t capacity)
    : window_(std::max<std::size_t>(1, capacity), 0.0), scratch_(window_.size(), 0.0) {}

void LatencyStatistics::record(double seconds) noexcept {
  window_[next_] = seconds;
  next_ = (next_ + 1) % window_.size();
  ++count_;
  max_ever_ = std::max(max_ever_, seconds);
}

LatencySummary LatencyStatistics::summary() const noexcept {
  LatencySummary summary;
  summary.count = count_;
  summary.max_ever = max_ever_;
  const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(count_, window_.size()));
  if (n == 0)
    return summary;
  std::copy(window_.begin(), window_.begin() + static_cast<std::ptrdiff_t>(n), scratch_.begin());
  const auto begin = scratch_.begin();
  const auto end = begin + static_cast<std::ptrdiff_t>(n);
  auto at = [&](double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(n - 1) + 0.5);
    std::nth_element(begin, begin + k, end);
    return *(begin + k);
  };
  summary.p50 = at(0.5);
  summary.p99 = at(0.99);
  summary.max = *std::max_element(begin, end);
  return summary;
}

double RateMeter::rate(double now) noexcept {
  if (last_time_ >= 0.0 && now > last_time_)
    last_rate_ = static_cast<double>(count_ - last_count_) / (now - last_time_);
  last_time_ = now;
  last_count_ = count_;
  return last_rate_;
}

}  // namespace adr_imitation::serve
