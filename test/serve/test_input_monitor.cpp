// serve::InputMonitor on an injected clock: a dead input after the grace period, a rate below
// or above the expected band, the way back, and what each state says.
#include <gtest/gtest.h>

#include "adr_imitation/serve/input_monitor.h"
#include "rate_stream.h"

namespace adr_imitation::serve {
namespace {

const std::string kSource = "adr_imitation/Observation on /adr/nobody";

using test_support::stream;

TEST(InputMonitor, NothingIsJudgedBeforeStart) {
  InputMonitor monitor({1.0, 100.0, 0.25});
  EXPECT_FALSE(monitor.update(100.0));
  EXPECT_EQ(monitor.state(), InputState::kWaiting);
  EXPECT_EQ(monitor.describe(kSource), "not started");
}

TEST(InputMonitor, NoObservationWithinTheGracePeriodIsADeadInput) {
  InputMonitor monitor({2.0, 0.0, 0.25});
  monitor.start(10.0);
  EXPECT_FALSE(monitor.update(11.9));
  EXPECT_EQ(monitor.state(), InputState::kWaiting);
  EXPECT_EQ(monitor.describe(kSource), "waiting for the first observation");
  EXPECT_TRUE(monitor.update(12.0));  // the change is reported once
  EXPECT_EQ(monitor.state(), InputState::kNoInput);
  EXPECT_TRUE(monitor.warning());
  EXPECT_EQ(monitor.describe(kSource),
            "no observation from adr_imitation/Observation on /adr/nobody in the 2 s since start "
            "(observation_grace_period)");
  EXPECT_FALSE(monitor.update(13.0));
  EXPECT_FALSE(monitor.update(60.0));
  // the first observation ends it (no rate band: any rate is fine)
  monitor.tick(60.1);
  EXPECT_TRUE(monitor.update(60.2));
  EXPECT_EQ(monitor.state(), InputState::kOk);
  EXPECT_FALSE(monitor.warning());
  EXPECT_EQ(monitor.describe(kSource), "observations arrive");
}

TEST(InputMonitor, AGracePeriodOfZeroNeverCallsTheInputDead) {
  InputMonitor monitor({0.0, 0.0, 0.25});
  monitor.start(0.0);
  EXPECT_FALSE(monitor.update(1000.0));
  EXPECT_EQ(monitor.state(), InputState::kWaiting);
}

TEST(InputMonitor, StartTwiceKeepsTheFirstStart) {
  InputMonitor monitor({1.0, 0.0, 0.25});
  monitor.start(0.0);
  monitor.start(5.0);
  EXPECT_TRUE(monitor.update(1.0));
  EXPECT_EQ(monitor.state(), InputState::kNoInput);
}

TEST(InputMonitor, ObservationsBeforeStartCount) {
  InputMonitor monitor({1.0, 0.0, 0.25});
  monitor.tick(0.5);
  monitor.start(1.0);
  EXPECT_TRUE(monitor.update(5.0));
  EXPECT_EQ(monitor.state(), InputState::kOk);
}

TEST(InputMonitor, TheWindowHoldsTenExpectedObservations) {
  EXPECT_EQ(InputMonitor({1.0, 0.0, 0.25}).window(), 1.0);
  EXPECT_EQ(InputMonitor({1.0, 100.0, 0.25}).window(), 1.0);
  EXPECT_EQ(InputMonitor({1.0, 2.0, 0.25}).window(), 5.0);
}

TEST(InputMonitor, ARateInsideTheBandIsFine) {
  InputMonitor monitor({1.0, 100.0, 0.25});
  monitor.start(0.0);
  EXPECT_EQ(stream(monitor, 100.0, 0.1, 10.0), 1);  // waiting -> ok, nothing after
  EXPECT_EQ(monitor.state(), InputState::kOk);
  EXPECT_NEAR(monitor.rate(), 100.0, 1.5);
  // 80 Hz is inside a band that starts at 75 Hz
  EXPECT_EQ(stream(monitor, 80.0, 10.0, 20.0), 0);
  EXPECT_NEAR(monitor.rate(), 80.0, 1.5);
  char text[64];
  std::snprintf(text, sizeof(text), "observations arrive (%.1f Hz)", monitor.rate());
  EXPECT_EQ(monitor.describe(kSource), text);
}

TEST(InputMonitor, ARateBelowTheBandWarnsOnceAndRecoversOnce) {
  InputMonitor monitor({1.0, 100.0, 0.25});
  monitor.start(0.0);
  stream(monitor, 100.0, 0.0, 5.0);
  ASSERT_EQ(monitor.state(), InputState::kOk);
  EXPECT_EQ(stream(monitor, 50.0, 5.0, 15.0), 1);
  EXPECT_EQ(monitor.state(), InputState::kRateLow);
  EXPECT_TRUE(monitor.warning());
  EXPECT_NEAR(monitor.rate(), 50.0, 1.5);
  char expected[256];
  std::snprintf(expected, sizeof(expected),
                "observations from %s at %.1f Hz, below the expected 100 Hz (the band starts at "
                "75 Hz; expected_observation_rate, observation_rate_tolerance)",
                kSource.c_str(), monitor.rate());
  EXPECT_EQ(monitor.describe(kSource), expected);
  // back to 100 Hz: one change
  EXPECT_EQ(stream(monitor, 100.0, 15.0, 25.0), 1);
  EXPECT_EQ(monitor.state(), InputState::kOk);
}

TEST(InputMonitor, ARateAboveTheBandWarnsOnceAndRecoversOnce) {
  InputMonitor monitor({1.0, 100.0, 0.25});
  monitor.start(0.0);
  stream(monitor, 100.0, 0.0, 5.0);
  ASSERT_EQ(monitor.state(), InputState::kOk);
  EXPECT_EQ(stream(monitor, 200.0, 5.0, 15.0), 1);
  EXPECT_EQ(monitor.state(), InputState::kRateHigh);
  EXPECT_TRUE(monitor.warning());
  char expected[256];
  std::snprintf(expected, sizeof(expected),
                "observations from %s at %.1f Hz, above the expected 100 Hz (the band ends at "
                "125 Hz; expected_observation_rate, observation_rate_tolerance)",
                kSource.c_str(), monitor.rate());
  EXPECT_EQ(monitor.describe(kSource), expected);
  EXPECT_EQ(stream(monitor, 100.0, 15.0, 25.0), 1);
  EXPECT_EQ(monitor.state(), InputState::kOk);
}

TEST(InputMonitor, ARateAtTheEdgeDoesNotFlap) {
  InputMonitor monitor({1.0, 100.0, 0.2});
  monitor.start(0.0);
  stream(monitor, 70.0, 0.0, 5.0);
  ASSERT_EQ(monitor.state(), InputState::kRateLow);
  // 85 Hz: inside the band (from 80 Hz) but not half a tolerance inside it (90 Hz)
  EXPECT_EQ(stream(monitor, 85.0, 5.0, 15.0), 0);
  EXPECT_EQ(monitor.state(), InputState::kRateLow);
  EXPECT_EQ(stream(monitor, 95.0, 15.0, 25.0), 1);
  EXPECT_EQ(monitor.state(), InputState::kOk);
  // and once fine, 85 Hz stays fine
  EXPECT_EQ(stream(monitor, 85.0, 25.0, 35.0), 0);
  EXPECT_EQ(monitor.state(), InputState::kOk);
}

TEST(InputMonitor, AnInputThatStopsIsBelowTheBand) {
  InputMonitor monitor({1.0, 100.0, 0.25});
  monitor.start(0.0);
  stream(monitor, 100.0, 0.0, 5.0);
  ASSERT_EQ(monitor.state(), InputState::kOk);
  int changes = 0;
  for (double t = 5.0; t <= 7.0; t += 0.25)
    changes += monitor.update(t);
  EXPECT_EQ(changes, 1);
  EXPECT_EQ(monitor.state(), InputState::kRateLow);
  EXPECT_EQ(monitor.rate(), 0.0);
}

TEST(InputMonitor, NoRateIsJudgedWithinTheGracePeriod) {
  InputMonitor monitor({10.0, 100.0, 0.25});
  monitor.start(0.0);
  stream(monitor, 10.0, 0.0, 9.0);  // slow, but still within the grace period
  EXPECT_EQ(monitor.state(), InputState::kOk);
  stream(monitor, 10.0, 9.0, 12.0);
  EXPECT_EQ(monitor.state(), InputState::kRateLow);
}

}  // namespace
}  // namespace adr_imitation::serve
