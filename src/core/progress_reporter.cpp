#include "adr_imitation/core/progress_reporter.h"

#include <cmath>
#include <cstdio>
#include <utility>

namespace adr_imitation::core {

double phase_eta_seconds(const Progress& p) {
  if (p.step >= p.total)
    return 0.0;
  if (p.step <= 0)
    return std::nan("");
  return p.phase_seconds / static_cast<double>(p.step) * static_cast<double>(p.total - p.step);
}

std::string progress_line(const Progress& p) {
  std::string line = "progress: phase " + p.phase + " step " + std::to_string(p.step) + "/" +
                     std::to_string(p.total);
  char text[96];
  for (const auto& [name, value] : p.losses) {
    std::snprintf(text, sizeof(text), " %s %.4g", name.c_str(), value);
    line += text;
  }
  const double eta = phase_eta_seconds(p);
  if (std::isnan(eta))
    std::snprintf(text, sizeof(text), " eta ? elapsed %.1fs", p.elapsed_seconds);
  else
    std::snprintf(text, sizeof(text), " eta %.0fs elapsed %.1fs", eta, p.elapsed_seconds);
  return line + text;
}

ProgressThrottle::ProgressThrottle(double interval_seconds, Clock clock)
    : interval_(interval_seconds), clock_(std::move(clock)) {}

bool ProgressThrottle::due(const Progress& p) {
  const double now = clock_();
  auto [last, first] = last_line_.emplace(p.phase, now);
  if (first || p.step >= p.total || now - last->second >= interval_) {
    last->second = now;
    return true;
  }
  return false;
}

}  // namespace adr_imitation::core
