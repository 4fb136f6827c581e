// The run's shared state and the bookkeeping of its phases.
#include "training_run.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace adr_imitation::core::training {

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t purpose) {
  return seed * 0x9E3779B97F4A7C15ULL + purpose * 0xD1B54A32D192ED03ULL + 1;
}

void gather(const Eigen::MatrixXf& source, const std::vector<std::int64_t>& indices,
            Eigen::MatrixXf& out) {
  out.resize(source.rows(), static_cast<Eigen::Index>(indices.size()));
  for (std::size_t k = 0; k < indices.size(); ++k)
    out.col(k) = source.col(indices[k]);
}

PhaseRunner::PhaseRunner(const char* phase, std::int64_t total, const TrainerConfig& config,
                         const ProgressCallback& progress, const std::atomic<bool>* cancel,
                         TrainingResult& result, Clock::time_point start,
                         const std::atomic<bool>* stop)
    : phase_(phase),
      total_(total),
      config_(config),
      progress_(progress),
      cancel_(cancel),
      result_(result),
      start_(start),
      stop_(stop),
      phase_start_(Clock::now()) {}

bool PhaseRunner::record(std::int64_t step, const Metrics& losses) {
  for (const auto& [name, value] : losses) {
    if (!std::isfinite(value)) {
      std::ostringstream message;
      message << "training diverged: " << name << " is " << value << " in phase " << phase_
              << " at step " << step << "; no model was written";
      result_.status = TrainingStatus::kDiverged;
      result_.message = message.str();
      return false;
    }
  }
  if (sums_.empty())
    sums_.assign(losses.size(), 0.0);
  for (std::size_t i = 0; i < losses.size(); ++i)
    sums_[i] += losses[i].second;
  ++count_;
  names_ = losses;
  if (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed)) {
    result_.status = TrainingStatus::kCancelled;
    result_.message = std::string("training cancelled in phase ") + phase_ + " at step " +
                      std::to_string(step) + "; no model was written";
    return false;
  }
  if (stop_ != nullptr && stop_->load(std::memory_order_relaxed)) {
    // a phase running beside this one failed; its result says why
    result_.status = TrainingStatus::kCancelled;
    result_.message.clear();
    return false;
  }
  if (step % config_.progress_interval == 0 || step == total_)
    flush(step);
  return true;
}

void PhaseRunner::finish() {
  PhaseMetrics metrics;
  metrics.phase = phase_;
  metrics.steps = total_;
  metrics.seconds = std::chrono::duration<double>(Clock::now() - phase_start_).count();
  metrics.final_losses = last_means_;
  result_.phases.push_back(metrics);
}

// the mean of the interval's losses into the history and to the callback
void PhaseRunner::flush(std::int64_t step) {
  Metrics means = names_;
  for (std::size_t i = 0; i < means.size(); ++i)
    means[i].second = sums_[i] / count_;
  std::fill(sums_.begin(), sums_.end(), 0.0);
  count_ = 0;
  last_means_ = means;
  result_.history.push_back({phase_, step, means});
  if (progress_) {
    const Clock::time_point now = Clock::now();
    progress_({phase_, step, total_, means, std::chrono::duration<double>(now - start_).count(),
               std::chrono::duration<double>(now - phase_start_).count()});
  }
}

TrainingRun::TrainingRun(const Dataset& dataset, const TrainerConfig& config,
                         const ProgressCallback& progress, const std::atomic<bool>* cancel)
    : dataset(dataset), config(config), progress(progress), cancel(cancel), start(Clock::now()) {}

bool TrainingRun::fail(TrainingStatus status, std::string message) {
  result.status = status;
  result.message = std::move(message);
  return false;
}

PhaseRunner TrainingRun::phase(const char* name, std::int64_t total) {
  return PhaseRunner(name, total, config, progress, cancel, result, start);
}

std::vector<std::int64_t> TrainingRun::episodes_of(const std::vector<std::int64_t>& samples) const {
  std::vector<std::int64_t> episodes(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k)
    episodes[k] = dataset.episode_ids[samples[k]];
  return episodes;
}

}  // namespace adr_imitation::core::training
