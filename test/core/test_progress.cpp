// Progress lines (core/progress_reporter.h) on a clock the test sets: a line per phase every
// 5 s plus each phase's first and last report, whatever the step count; two phases reporting
// alternately (the density models train side by side) each keep their own lines and ETA.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "adr_imitation/core/progress_reporter.h"

namespace adr_imitation::core {
namespace {

Progress report(const std::string& phase, std::int64_t step, std::int64_t total,
                double phase_seconds, double elapsed_seconds = 0.0) {
  Progress p;
  p.phase = phase;
  p.step = step;
  p.total = total;
  p.phase_seconds = phase_seconds;
  p.elapsed_seconds = elapsed_seconds;
  return p;
}

TEST(ProgressEta, ComesFromThePhasesOwnRate) {
  EXPECT_DOUBLE_EQ(phase_eta_seconds(report("vae_expert", 200, 1000, 10.0)), 40.0);
  EXPECT_DOUBLE_EQ(phase_eta_seconds(report("vae_expert", 1000, 1000, 50.0)), 0.0);
  EXPECT_TRUE(std::isnan(phase_eta_seconds(report("vae_expert", 0, 1000, 0.0))));
}

TEST(ProgressLine, NamesPhaseStepLossesEtaAndElapsed) {
  Progress p = report("vae_expert", 200, 1000, 10.0, 12.34);
  p.losses = {{"elbo", 1.23456}, {"kl", 0.5}};
  EXPECT_EQ(progress_line(p),
            "progress: phase vae_expert step 200/1000 elbo 1.235 kl 0.5 eta 40s elapsed 12.3s");
  EXPECT_EQ(progress_line(report("weights", 0, 1, 0.0, 3.0)),
            "progress: phase weights step 0/1 eta ? elapsed 3.0s");
}

// 10 000 steps reported every 100 steps at 5 ms a step: 0.5 s between reports, 50 s in all
TEST(ProgressThrottle, OneLineEveryFiveSecondsNotEveryReport) {
  double now = 0.0;
  ProgressThrottle throttle(5.0, [&] { return now; });
  std::vector<std::int64_t> printed;
  for (std::int64_t step = 100; step <= 10000; step += 100) {
    now = static_cast<double>(step) / 200.0;
    if (throttle.due(report("policy", step, 10000, now)))
      printed.push_back(step);
  }
  // the first report, one every 5 s (1000 steps), the last
  std::vector<std::int64_t> expected = {100};
  for (std::int64_t step = 1100; step <= 10000; step += 1000)
    expected.push_back(step);
  expected.push_back(10000);
  EXPECT_EQ(printed, expected);
}

// two phases report alternately, as the two density models do: each gets its first line, a
// line per 5 s and its last line, and the ETA of each comes from its own steps
TEST(ProgressThrottle, PhasesSideBySideEachKeepTheirLinesAndEta) {
  double now = 0.0;
  ProgressThrottle throttle(5.0, [&] { return now; });
  std::map<std::string, std::vector<std::int64_t>> printed;
  std::map<std::string, double> last_eta;
  for (std::int64_t step = 100; step <= 2000; step += 100) {
    now = static_cast<double>(step) / 100.0;  // 20 s in all
    // the expert model is half as fast as the suboptimal one
    for (const auto& [phase, seconds] : {std::pair<std::string, double>{"vae_suboptimal", now},
                                         std::pair<std::string, double>{"vae_expert", 2.0 * now}}) {
      const std::int64_t total = 2000;
      const Progress p = report(phase, step, total, seconds);
      if (throttle.due(p)) {
        printed[phase].push_back(step);
        last_eta[phase] = phase_eta_seconds(p);
      }
      if (step == 1000) {
        EXPECT_DOUBLE_EQ(phase_eta_seconds(p), phase == "vae_expert" ? 20.0 : 10.0) << phase;
      }
    }
  }
  const std::vector<std::int64_t> expected = {100, 600, 1100, 1600, 2000};
  EXPECT_EQ(printed["vae_suboptimal"], expected);
  EXPECT_EQ(printed["vae_expert"], expected);
  EXPECT_DOUBLE_EQ(last_eta["vae_expert"], 0.0);
}

TEST(ProgressThrottle, APhaseThatStartsLaterGetsItsFirstLineAtOnce) {
  double now = 0.0;
  ProgressThrottle throttle(5.0, [&] { return now; });
  EXPECT_TRUE(throttle.due(report("vae_expert", 100, 1000, 1.0)));
  now = 1.0;
  EXPECT_FALSE(throttle.due(report("vae_expert", 200, 1000, 2.0)));
  EXPECT_TRUE(throttle.due(report("weights", 1, 1, 0.5)));
  EXPECT_TRUE(throttle.due(report("policy", 100, 1000, 0.1)));
  now = 5.9;
  EXPECT_FALSE(throttle.due(report("policy", 200, 1000, 5.0)));
  now = 6.0;
  EXPECT_TRUE(throttle.due(report("policy", 300, 1000, 5.1)));
}

}  // namespace
}  // namespace adr_imitation::core
