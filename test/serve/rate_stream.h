// Drives a rate monitor (serve::RateBand, serve::InputMonitor) on an injected clock: the tests
// of both feed it the same way.
#pragma once

namespace adr_imitation::serve::test_support {

/// Events at `rate` Hz over [from, to) seconds, with update() every 0.25 s as the server's
/// timer calls it; returns the number of state changes update() reported.
template <typename Monitor>
int stream(Monitor& monitor, double rate, double from, double to) {
  int changes = 0;
  double next_update = from;
  for (double t = from; t < to; t += 1.0 / rate) {
    while (next_update <= t) {
      changes += monitor.update(next_update);
      next_update += 0.25;
    }
    monitor.tick(t);
  }
  for (; next_update < to; next_update += 0.25)
    changes += monitor.update(next_update);
  return changes;
}

}  // namespace adr_imitation::serve::test_support
