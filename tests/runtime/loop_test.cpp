#include "pointguard/app/runtime/periodic_loop.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <charconv>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "pointguard/app/runtime/clock.h"
#include "pointguard/app/runtime/lockstep_scheduler.h"
#include "pointguard/app/runtime/periodic_thread.h"
#include "pointguard/app/runtime/spsc_queue.h"
#include "pointguard/app/runtime/realtime.h"
#include "support/allocation_counter.h"

namespace pointguard::app {

namespace {

// A clock whose wake-ups come late by scripted amounts and whose time advances by the work
// the tick function reports: overruns become deterministic.
class ScriptedClock final : public Clock {
 public:
  explicit ScriptedClock(std::vector<std::int64_t> lateness_ns) : lateness_ns_(std::move(lateness_ns)) {}
  std::int64_t NowNs() const override { return now_ns_; }
  bool SleepUntilNs(std::int64_t deadline_ns) override {
    const std::int64_t late = sleeps_ < lateness_ns_.size() ? lateness_ns_[sleeps_] : 0;
    ++sleeps_;
    now_ns_ = std::max(now_ns_, deadline_ns + late);
    return true;
  }
  bool IsRealTime() const override { return false; }
  void Work(std::int64_t ns) { now_ns_ += ns; }

 private:
  std::vector<std::int64_t> lateness_ns_;
  std::size_t sleeps_ = 0;
  std::int64_t now_ns_ = 0;
};

TEST(PeriodicLoop, LockstepTicksLandExactlyOnDeadlines) {
  SimulatedClock clock(7);
  PeriodicLoop loop(clock, {.period_ns = 5 * kNsPerMillisecond, .max_ticks = 400});
  std::int64_t expected_tick = 0;
  const LoopStats& stats = loop.Run([&](const TickInfo& tick) {
    EXPECT_EQ(tick.tick, expected_tick);
    EXPECT_EQ(tick.deadline_ns, 7 + (expected_tick + 1) * 5 * kNsPerMillisecond)
        << "deadline k is start + (k + 1) periods";
    EXPECT_EQ(tick.wake_ns, tick.deadline_ns) << "simulated time wakes exactly on time";
    ++expected_tick;
    return true;
  });
  EXPECT_EQ(stats.ticks, 400);
  EXPECT_EQ(stats.deadline_misses, 0);
  EXPECT_EQ(stats.lateness.max_ns(), 0);
  EXPECT_EQ(clock.NowNs(), 7 + 400 * 5 * kNsPerMillisecond);
}

TEST(PeriodicLoop, OverrunsCountAsMissesAndWholeLostPeriodsAreSkipped) {
  constexpr std::int64_t kPeriod = 1'000;
  // Wake-ups: on time; 300 ns late; on time ...
  ScriptedClock clock({0, 300, 0, 0, 0});
  PeriodicLoop loop(clock, {.period_ns = kPeriod, .max_ticks = 5, .first_deadline_ns = kPeriod});
  std::vector<TickInfo> seen;
  // Work per tick: 500 (fits), 800 (300 late + 800 ends past the next release: miss),
  // 3'500 (ends 2.5 periods later: a miss and 2 skipped releases), 100, 100.
  const std::vector<std::int64_t> work = {500, 800, 3'500, 100, 100};
  const LoopStats& stats = loop.Run([&](const TickInfo& tick) {
    seen.push_back(tick);
    clock.Work(work[static_cast<std::size_t>(tick.tick)]);
    return true;
  });
  ASSERT_EQ(seen.size(), 5u);
  EXPECT_EQ(seen[1].wake_ns - seen[1].deadline_ns, 300);
  EXPECT_EQ(seen[2].release, 2) << "the late tick 1 overran into release 2, which runs late";
  EXPECT_EQ(seen[2].wake_ns, 3'100) << "release 2 starts at once when its deadline passed";
  EXPECT_EQ(seen[3].release, 5) << "tick 2 ended at 6'600: releases 3 and 4 are skipped";
  EXPECT_EQ(seen[3].deadline_ns, 6'000);
  EXPECT_EQ(stats.skipped_periods, 2);
  EXPECT_EQ(stats.deadline_misses, 2 + 2) << "ticks 1 and 2 overran, plus 2 skipped releases";
  EXPECT_EQ(stats.ticks, 5);
  EXPECT_DOUBLE_EQ(stats.miss_fraction(), 4.0 / 7.0);
  EXPECT_EQ(stats.lateness.max_ns(), 600) << "release 5 woke at 6'600, 600 late";
}

TEST(PeriodicLoop, StopFlagAndTickReturnValueEndTheLoop) {
  SimulatedClock clock;
  std::atomic<bool> stop{false};
  PeriodicLoop loop(clock, {.period_ns = 10});
  const LoopStats& stats = loop.Run(
      [&](const TickInfo& tick) {
        if (tick.tick == 9) stop.store(true);
        return true;
      },
      stop);
  EXPECT_EQ(stats.ticks, 10) << "the tick that raised the flag is the last one";

  stop.store(false);
  const LoopStats& again = loop.Run([](const TickInfo& tick) { return tick.tick < 4; }, stop);
  EXPECT_EQ(again.ticks, 5) << "returning false ends the loop after that tick";
}

TEST(PeriodicLoop, RejectsANonPositivePeriod) {
  SimulatedClock clock;
  EXPECT_THROW(PeriodicLoop(clock, {.period_ns = 0}), std::invalid_argument);
}

TEST(PeriodicLoop, RealTimeTicksDoNotAllocate) {
  SteadyClock clock;
  PeriodicLoop loop(clock, {.period_ns = kNsPerMillisecond, .max_ticks = 50});
  std::int64_t allocations_in_ticks = -1;
  std::int64_t previous_deadline = 0;
  bool deadlines_increase = true;
  bool woke_after_deadline = true;
  const std::int64_t before = ::pointguard::testing::ThreadAllocations();
  loop.Run([&](const TickInfo& tick) {
    deadlines_increase = deadlines_increase && tick.deadline_ns > previous_deadline;
    woke_after_deadline = woke_after_deadline && tick.wake_ns >= tick.deadline_ns;
    previous_deadline = tick.deadline_ns;
    return true;
  });
  allocations_in_ticks = ::pointguard::testing::ThreadAllocations() - before;
  EXPECT_EQ(allocations_in_ticks, 0) << "the loop must not allocate per tick";
  EXPECT_EQ(loop.stats().ticks, 50);
  EXPECT_TRUE(deadlines_increase);
  EXPECT_TRUE(woke_after_deadline) << "clock_nanosleep(TIMER_ABSTIME) never returns early";
  EXPECT_EQ(loop.stats().lateness.count(), 50);
}

TEST(Realtime, ReportsWhatWasGrantedAndWhy) {
  // In a thread of its own, so the test runner keeps its scheduling class.
  RealtimeReport report;
  std::thread([&] {
    report = ApplyRealtime({.fifo = true, .fifo_priority = 10, .lock_memory = false});
    RevertRealtime(report);
  }).join();
  EXPECT_TRUE(report.fifo_requested);
  EXPECT_FALSE(report.mlock_requested);
  EXPECT_FALSE(report.mlock_granted);
  EXPECT_EQ(report.fifo_granted, report.fifo_detail.empty())
      << "a refusal carries its reason, a grant none: " << report.Describe();
  const std::string line = report.Describe();
  EXPECT_NE(line.find("SCHED_FIFO 10: "), std::string::npos) << line;
  EXPECT_NE(line.find("mlockall: not requested"), std::string::npos) << line;
}

TEST(Realtime, AnOutOfRangePriorityIsRefusedWithTheRange) {
  RealtimeReport report;
  std::thread([&] { report = ApplyRealtime({.fifo = true, .fifo_priority = 500, .lock_memory = false}); }).join();
  EXPECT_FALSE(report.fifo_granted);
  EXPECT_NE(report.fifo_detail.find("outside [1, 99]"), std::string::npos) << report.fifo_detail;
}

TEST(LockstepScheduler, InterleavesCapturesResultsAndTicksInTimeOrder) {
  SimulatedClock clock;
  LockstepScheduler schedule(clock, {.perception_latency_ns = 30 * kNsPerMillisecond,
                                     .duration_ns = kNsPerSecond});
  int ticks = 0, captures = 0, results = 0;
  LockstepEvent previous{};
  bool first = true;
  for (LockstepEvent e; schedule.Next(&e);) {
    EXPECT_EQ(clock.NowNs(), e.t_ns) << "the clock reads the event's time";
    if (!first) {
      EXPECT_TRUE(e.t_ns > previous.t_ns ||
                  (e.t_ns == previous.t_ns && e.kind > previous.kind))
          << "events must be in (time, kind) order";
    }
    switch (e.kind) {
      case LockstepEvent::Kind::kCapture:
        EXPECT_EQ(e.t_ns, e.index * 100 * kNsPerMillisecond);
        ++captures;
        break;
      case LockstepEvent::Kind::kPerceptionResult:
        EXPECT_EQ(e.t_ns, e.capture_ns + 30 * kNsPerMillisecond) << "result after the latency";
        ++results;
        break;
      case LockstepEvent::Kind::kControlTick:
        EXPECT_EQ(e.t_ns, e.index * 5 * kNsPerMillisecond);
        ++ticks;
        break;
    }
    previous = e;
    first = false;
  }
  EXPECT_EQ(ticks, 200) << "1 s at 200 Hz";
  EXPECT_EQ(captures, 10) << "1 s at 10 Hz";
  EXPECT_EQ(results, 10) << "the last result, at 930 ms, is inside the run";
}

TEST(LockstepScheduler, ResultDueAtATickIsSeenByThatTick) {
  SimulatedClock clock;
  LockstepScheduler schedule(clock, {.perception_latency_ns = 10 * kNsPerMillisecond,
                                     .duration_ns = 20 * kNsPerMillisecond});
  std::string order;
  for (LockstepEvent e; schedule.Next(&e);) {
    order += e.kind == LockstepEvent::Kind::kCapture            ? 'C'
             : e.kind == LockstepEvent::Kind::kPerceptionResult ? 'R'
                                                                : 'T';
  }
  EXPECT_EQ(order, "CTTRTT") << "capture and tick at 0, tick at 5 ms, result before the 10 ms tick";
}

TEST(LockstepScheduler, UsesDatasetTimestampsFromTheStart) {
  SimulatedClock clock;
  LockstepScheduler schedule(
      clock, {.start_ns = 100, .duration_ns = 1'000, .capture_times_ns = {50, 100, 420, 990, 1'200}});
  std::vector<std::int64_t> frames;
  for (LockstepEvent e; schedule.Next(&e);) {
    if (e.kind == LockstepEvent::Kind::kPerceptionResult) frames.push_back(e.index);
  }
  EXPECT_EQ(frames, (std::vector<std::int64_t>{1, 2, 3}))
      << "frames before start and after the end are not delivered; indices are the dataset's";
  EXPECT_THROW(LockstepScheduler(clock, {.duration_ns = 1, .capture_times_ns = {5, 3}}),
               std::invalid_argument);
  EXPECT_THROW(LockstepScheduler(clock, {.control_period_ns = 0}), std::invalid_argument);
  EXPECT_THROW(LockstepScheduler(clock, {.perception_latency_ns = -1}), std::invalid_argument);
}

// A miniature closed loop: noisy 10 Hz measurements of a moving point, delivered after a
// latency, tracked by a 200 Hz first-order controller. Returns its log as CSV text.
std::string RunMiniatureLoop(std::int64_t latency_ns) {
  SimulatedClock clock;
  LockstepScheduler schedule(clock, {.perception_latency_ns = latency_ns,
                                     .duration_ns = 3 * kNsPerSecond});
  std::mt19937_64 noise_source(7);
  std::normal_distribution<double> noise(0.0, 0.002);  // [m]
  std::vector<double> measured;                        // by frame index
  double target = 0.0, x = 0.0;                        // [m]
  std::string log;
  // Each value as the shortest text that parses back to it: equal text is equal bits.
  const auto append = [&log](auto value, char end) {
    char text[32];
    log.append(text, std::to_chars(text, text + sizeof text, value).ptr);
    log.push_back(end);
  };
  for (LockstepEvent e; schedule.Next(&e);) {
    const double t = static_cast<double>(e.t_ns) * 1e-9;
    switch (e.kind) {
      case LockstepEvent::Kind::kCapture:
        measured.push_back(0.3 * std::sin(2.0 * t) + noise(noise_source));
        break;
      case LockstepEvent::Kind::kPerceptionResult:
        target = measured[static_cast<std::size_t>(e.index)];
        break;
      case LockstepEvent::Kind::kControlTick:
        x += 8.0 * (target - x) * 0.005;
        append(e.t_ns, ',');
        append(e.index, ',');
        append(x, ',');
        append(target, '\n');
        break;
    }
  }
  return log;
}

TEST(LockstepScheduler, IdenticalInputsGiveBitIdenticalLogs) {
  const std::string first = RunMiniatureLoop(30 * kNsPerMillisecond);
  const std::string second = RunMiniatureLoop(30 * kNsPerMillisecond);
  EXPECT_EQ(std::count(first.begin(), first.end(), '\n'), 600);
  EXPECT_EQ(first, second) << "lockstep runs must repeat bit for bit";
  EXPECT_NE(first, RunMiniatureLoop(60 * kNsPerMillisecond))
      << "the modelled latency must change the run";
}

// The --realtime pattern: another thread hands samples to the control thread through a
// lock-free queue; the control thread drains it every tick and stops on the flag.
TEST(PeriodicThread, DrainsALockFreeHandOffEveryTickAndStopsOnTheFlag) {
  std::atomic<bool> stop{false};
  SpscQueue<int> samples(16);
  std::vector<int> received;
  received.reserve(200);
  {
    PeriodicThread control(
        {.period_ns = kNsPerMillisecond, .max_ticks = 5'000}, {.fifo = true, .fifo_priority = 10, .lock_memory = false},
        [&](const TickInfo&) {
          int sample = 0;
          while (samples.TryPop(&sample)) received.push_back(sample);
          return true;
        },
        stop);
    for (int i = 0; i < 200; ++i) {
      while (!samples.TryPush(i)) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    while (samples.Size() > 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    stop.store(true);
    control.Join();
    EXPECT_LT(control.stats().ticks, 5'000) << "the flag, not max_ticks, ended the loop";
    EXPECT_GT(control.stats().ticks, 0);
    EXPECT_TRUE(control.realtime().fifo_requested);
    EXPECT_FALSE(control.realtime().mlock_requested);
  }
  ASSERT_EQ(received.size(), 200u) << "every sample handed over must arrive";
  for (int i = 0; i < 200; ++i) ASSERT_EQ(received[static_cast<std::size_t>(i)], i) << "in order";
}

}  // namespace
}  // namespace pointguard::app
