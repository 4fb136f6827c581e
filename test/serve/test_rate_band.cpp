// serve::RateBand on an injected clock (no sleeps): the measurement window, a rate below and
// above the band, the way back with hysteresis, a stream that stops, and what each state says.
#include <gtest/gtest.h>

#include <cstdio>

#include "adr_imitation/serve/rate_band.h"
#include "rate_stream.h"

namespace adr_imitation::serve {
namespace {

const std::string kParameters = "expected_action_rate, action_rate_tolerance";

using test_support::stream;

TEST(RateBand, TheBandAndTheWindow) {
  const RateBand band(100.0, 0.25);
  EXPECT_EQ(band.lower(), 75.0);
  EXPECT_EQ(band.upper(), 125.0);
  EXPECT_EQ(band.window(), 1.0);
  EXPECT_EQ(RateBand(2.0, 0.25).window(), 5.0);  // ten expected events
  EXPECT_EQ(RateBand(0.0, 0.25).window(), 1.0);
}

TEST(RateBand, NothingIsJudgedBeforeAWindowIsComplete) {
  RateBand band(100.0, 0.25);
  EXPECT_FALSE(band.update(10.0));  // no event yet: no window
  EXPECT_EQ(band.state(), RateState::kUnjudged);
  band.tick(10.0);  // the window starts here
  band.tick(10.5);
  EXPECT_FALSE(band.update(10.9));
  EXPECT_FALSE(band.measured());
  EXPECT_EQ(band.describe("published actions", kParameters), "published actions");
  // one event after the window's start in its second: far below
  EXPECT_TRUE(band.update(11.0));
  EXPECT_EQ(band.state(), RateState::kBelow);
  EXPECT_EQ(band.rate(), 1.0);
}

TEST(RateBand, WithoutAnExpectedRateOnlyTheRateIsMeasured) {
  RateBand band(0.0, 0.25);
  EXPECT_EQ(stream(band, 40.0, 0.0, 5.0), 0);
  EXPECT_EQ(band.state(), RateState::kUnjudged);
  EXPECT_FALSE(band.outside());
  EXPECT_NEAR(band.rate(), 40.0, 1.5);
}

TEST(RateBand, ARateInsideTheBandIsInside) {
  RateBand band(100.0, 0.25);
  EXPECT_EQ(stream(band, 100.0, 0.0, 5.0), 1);  // unjudged -> inside, nothing after
  EXPECT_EQ(band.state(), RateState::kInside);
  EXPECT_EQ(stream(band, 80.0, 5.0, 10.0), 0);
  EXPECT_EQ(stream(band, 120.0, 10.0, 15.0), 0);
  char expected[64];
  std::snprintf(expected, sizeof(expected), "published actions at %.1f Hz", band.rate());
  EXPECT_EQ(band.describe("published actions", kParameters), expected);
}

TEST(RateBand, BelowTheBandOnceAndBackOnce) {
  RateBand band(100.0, 0.25);
  stream(band, 100.0, 0.0, 5.0);
  EXPECT_EQ(stream(band, 50.0, 5.0, 15.0), 1);
  EXPECT_EQ(band.state(), RateState::kBelow);
  EXPECT_TRUE(band.outside());
  char expected[256];
  std::snprintf(expected, sizeof(expected),
                "published actions at %.1f Hz, below the expected 100 Hz (the band starts at 75 "
                "Hz; expected_action_rate, action_rate_tolerance)",
                band.rate());
  EXPECT_EQ(band.describe("published actions", kParameters), expected);
  EXPECT_EQ(stream(band, 100.0, 15.0, 25.0), 1);
  EXPECT_EQ(band.state(), RateState::kInside);
}

TEST(RateBand, AboveTheBandOnceAndBackOnce) {
  RateBand band(100.0, 0.25);
  stream(band, 100.0, 0.0, 5.0);
  EXPECT_EQ(stream(band, 200.0, 5.0, 15.0), 1);
  EXPECT_EQ(band.state(), RateState::kAbove);
  EXPECT_TRUE(band.outside());
  EXPECT_NEAR(band.rate(), 200.0, 2.5);
  char expected[256];
  std::snprintf(expected, sizeof(expected),
                "published actions at %.1f Hz, above the expected 100 Hz (the band ends at 125 "
                "Hz; expected_action_rate, action_rate_tolerance)",
                band.rate());
  EXPECT_EQ(band.describe("published actions", kParameters), expected);
  EXPECT_EQ(stream(band, 100.0, 15.0, 25.0), 1);
  EXPECT_EQ(band.state(), RateState::kInside);
}

TEST(RateBand, ARateAtAnEdgeDoesNotFlap) {
  RateBand band(100.0, 0.2);  // [80, 120]; back inside at 90 and 110
  stream(band, 70.0, 0.0, 5.0);
  ASSERT_EQ(band.state(), RateState::kBelow);
  EXPECT_EQ(stream(band, 85.0, 5.0, 15.0), 0);  // inside, not half a tolerance inside
  EXPECT_EQ(band.state(), RateState::kBelow);
  EXPECT_EQ(stream(band, 95.0, 15.0, 25.0), 1);
  EXPECT_EQ(band.state(), RateState::kInside);
  EXPECT_EQ(stream(band, 85.0, 25.0, 35.0), 0);  // once inside, 85 Hz stays inside
  EXPECT_EQ(stream(band, 130.0, 35.0, 45.0), 1);
  ASSERT_EQ(band.state(), RateState::kAbove);
  EXPECT_EQ(stream(band, 115.0, 45.0, 55.0), 0);
  EXPECT_EQ(band.state(), RateState::kAbove);
  EXPECT_EQ(stream(band, 105.0, 55.0, 65.0), 1);
  EXPECT_EQ(band.state(), RateState::kInside);
  // straight from one side to the other
  EXPECT_EQ(stream(band, 50.0, 65.0, 75.0), 1);
  EXPECT_EQ(stream(band, 200.0, 75.0, 85.0), 1);
  EXPECT_EQ(band.state(), RateState::kAbove);
}

TEST(RateBand, AStreamThatStopsIsBelowTheBand) {
  RateBand band(100.0, 0.25);
  stream(band, 100.0, 0.0, 5.0);
  ASSERT_EQ(band.state(), RateState::kInside);
  int changes = 0;
  for (double t = 5.0; t <= 7.0; t += 0.25)
    changes += band.update(t);
  EXPECT_EQ(changes, 1);
  EXPECT_EQ(band.state(), RateState::kBelow);
  EXPECT_EQ(band.rate(), 0.0);
}

TEST(RateBand, NotJudgingLeavesItUnjudged) {
  RateBand band(100.0, 0.25);
  for (double t = 0.0; t < 3.0; t += 0.1)
    band.tick(t);
  EXPECT_FALSE(band.update(3.0, false));
  EXPECT_TRUE(band.measured());
  EXPECT_EQ(band.state(), RateState::kUnjudged);
  EXPECT_TRUE(band.update(3.25));  // judged now: 10 Hz is below
  EXPECT_EQ(band.state(), RateState::kBelow);
}

}  // namespace
}  // namespace adr_imitation::serve
