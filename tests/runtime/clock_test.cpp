#include "pointguard/app/runtime/clock.h"

#include <gtest/gtest.h>

#include "pointguard/app/runtime/latency_stats.h"

namespace pointguard::app {
namespace {

TEST(SimulatedClock, MovesOnlyWhenTold) {
  SimulatedClock clock(1'000);
  EXPECT_EQ(clock.NowNs(), 1'000);
  EXPECT_EQ(clock.NowNs(), 1'000) << "reading the clock must not advance it";
  EXPECT_TRUE(clock.SleepUntilNs(5'000));
  EXPECT_EQ(clock.NowNs(), 5'000) << "a sleep jumps to its deadline";
  EXPECT_TRUE(clock.SleepUntilNs(2'000));
  EXPECT_EQ(clock.NowNs(), 5'000) << "a deadline in the past must not move time back";
  clock.AdvanceNs(250);
  EXPECT_EQ(clock.NowNs(), 5'250);
  clock.AdvanceNs(-100);
  EXPECT_EQ(clock.NowNs(), 5'250) << "negative steps are ignored";
  EXPECT_FALSE(clock.IsRealTime());
}

TEST(SteadyClock, SleepsUntilAnAbsoluteDeadline) {
  SteadyClock clock;
  EXPECT_TRUE(clock.IsRealTime());
  const std::int64_t start = clock.NowNs();
  const std::int64_t deadline = start + 2 * kNsPerMillisecond;
  EXPECT_TRUE(clock.SleepUntilNs(deadline));
  EXPECT_GE(clock.NowNs(), deadline) << "clock_nanosleep(TIMER_ABSTIME) returned early";
  const std::int64_t before = clock.NowNs();
  EXPECT_TRUE(clock.SleepUntilNs(start)) << "a past deadline returns at once";
  EXPECT_GE(clock.NowNs(), before) << "CLOCK_MONOTONIC went backwards";
}

TEST(LatencyStats, QuantilesAreExactToOneBin) {
  LatencyStats stats;
  // 1..100 us: median 50 us, p99 99 us, max 100 us.
  for (int us = 100; us >= 1; --us) stats.Add(us * kNsPerMicrosecond + 1);
  EXPECT_EQ(stats.count(), 100);
  EXPECT_EQ(stats.median_ns(), 51 * kNsPerMicrosecond) << "upper edge of the bin of 50.001 us";
  EXPECT_EQ(stats.p99_ns(), 100 * kNsPerMicrosecond);
  EXPECT_EQ(stats.max_ns(), 100 * kNsPerMicrosecond + 1);
  EXPECT_EQ(stats.QuantileNs(1.0), stats.max_ns());
  EXPECT_NEAR(stats.mean_ns(), 50.5 * kNsPerMicrosecond + 1, 1e-9);
}

TEST(LatencyStats, OverflowAndNegativeSamples) {
  LatencyStats stats;
  EXPECT_EQ(stats.median_ns(), 0) << "no samples: 0";
  stats.Add(-5'000);  // an early wake-up counts as on time
  stats.Add(LatencyStats::kRangeNs * 3);
  stats.Add(LatencyStats::kRangeNs * 2);
  EXPECT_EQ(stats.QuantileNs(0.0), LatencyStats::kBinNs) << "the 0 sample's bin";
  EXPECT_EQ(stats.median_ns(), LatencyStats::kRangeNs * 3)
      << "a quantile in the overflow reports the maximum";
  EXPECT_EQ(stats.max_ns(), LatencyStats::kRangeNs * 3);
  stats.Reset();
  EXPECT_EQ(stats.count(), 0);
  EXPECT_EQ(stats.max_ns(), 0);
}

}  // namespace
}  // namespace pointguard::app
