// Progress lines of a training for logs and terminals, from core::train()'s reports: which
// reports become lines (by steady time, not by step count) and each phase's time left. The
// two density-model phases train side by side and report alternately, so every phase keeps its
// own times: the time between two reports says nothing about either phase's rate.
#pragma once

#include <functional>
#include <map>
#include <string>

#include "adr_imitation/core/steady_clock.h"
#include "adr_imitation/core/trainer.h"

namespace adr_imitation::core {

/// Seconds left in the phase of `p` at the rate of its steps so far:
/// p.phase_seconds / p.step * (p.total - p.step). 0 once the phase has reached its total; NaN
/// before its first step (no rate yet).
double phase_eta_seconds(const Progress& p);

/// The line of a report for logs (no terminal):
///   "progress: phase vae_expert step 200/1500 elbo 1.234 kl 0.5 eta 65s elapsed 12.3s"
/// (losses with 4 significant digits; the ETA of phase_eta_seconds(), "eta ?" without one;
/// elapsed since the training started).
std::string progress_line(const Progress& p);

/// Decides which reports are printed: a phase's first report (the phase started), its last
/// (step == total: the phase ended), and otherwise one whenever `interval_seconds` of the clock
/// have passed since the phase's last printed line. Each phase has its own last line, so phases
/// that run side by side each get a line per interval.
class ProgressThrottle {
 public:
  using Clock = std::function<double()>;  ///< seconds, never going back

  /// `clock` defaults to steady_seconds(); tests give their own.
  explicit ProgressThrottle(double interval_seconds, Clock clock = steady_seconds);

  /// True when `p` is to be printed (and then counts as its phase's last line).
  bool due(const Progress& p);

 private:
  double interval_;
  Clock clock_;
  std::map<std::string, double> last_line_;  ///< phase -> clock time of its last line
};

}  // namespace adr_imitation::core
