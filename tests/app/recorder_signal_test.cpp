// The recorder survives a stop signal: every row committed before SIGTERM is on disk.
#include <gtest/gtest.h>
#include <pthread.h>

#include <csignal>
#include <thread>

#include "pointguard/app/record/csv_reader.h"
#include "pointguard/app/record/csv_writer.h"
#include "pointguard/app/runtime/clock.h"
#include "pointguard/app/runtime/periodic_loop.h"
#include "pointguard/app/runtime/stop_signal.h"
#include "support/scratch_dir.h"

namespace pointguard::app {
namespace {

// A real-time loop that records every tick is stopped by SIGTERM from another thread: the
// loop returns, and every row committed before the stop is in the file.
TEST(StopSignal, ASignalMidRunStopsTheLoopAndKeepsEveryRecordedRow) {
  pointguard::testing::ScratchDir dir;
  ClearStop();
  ScopedStopHandlers handlers;
  const pthread_t loop_thread = pthread_self();
  std::int64_t ticks = 0;
  {
    ThreadedCsvLogWriter log(dir.File("log.csv"), LogSchema({"t_ns", "tick"}));
    SteadyClock clock;
    PeriodicLoop loop(clock, {.period_ns = kNsPerMillisecond, .max_ticks = 100'000});
    std::thread killer;
    loop.Run([&](const TickInfo& tick) {
      if (LogRow* row = log.BeginRow()) {
        row->Set(0, tick.deadline_ns);
        row->Set(1, tick.tick);
        log.CommitRow();
      }
      // After 30 ticks, SIGTERM the loop's own thread, as a terminal or systemd would.
      if (tick.tick == 30) killer = std::thread([&] { pthread_kill(loop_thread, SIGTERM); });
      return true;
    });
    killer.join();
    ticks = loop.stats().ticks;
    EXPECT_TRUE(StopRequested());
    EXPECT_LT(ticks, 100'000) << "the signal must end the loop";
    EXPECT_GE(ticks, 31);
    EXPECT_EQ(log.rows_dropped(), 0);
    log.Close();
  }
  const LogTable table = ReadCsvLog(dir.File("log.csv"));
  EXPECT_EQ(static_cast<std::int64_t>(table.rows()), ticks) << "every tick's row must be on disk";
  ClearStop();
}

}  // namespace
}  // namespace pointguard::app
