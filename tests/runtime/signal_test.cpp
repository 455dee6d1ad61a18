#include "pointguard/app/runtime/stop_signal.h"

#include <gtest/gtest.h>
#include <pthread.h>

#include <csignal>
#include <thread>


namespace pointguard::app {
namespace {

TEST(StopSignal, SigintAndSigtermSetTheFlag) {
  for (const int signal_number : {SIGINT, SIGTERM}) {
    ClearStop();
    ScopedStopHandlers handlers;
    ASSERT_FALSE(StopRequested());
    std::raise(signal_number);
    EXPECT_TRUE(StopRequested()) << "signal " << signal_number << " must request a stop";
    EXPECT_EQ(StopSignal(), signal_number);
  }
  ClearStop();
}

TEST(StopSignal, HandlersAreRestoredOnScopeExit) {
  struct sigaction before {};
  sigaction(SIGINT, nullptr, &before);
  {
    ScopedStopHandlers handlers;
    struct sigaction during {};
    sigaction(SIGINT, nullptr, &during);
    EXPECT_NE(during.sa_handler, before.sa_handler);
  }
  struct sigaction after {};
  sigaction(SIGINT, nullptr, &after);
  EXPECT_EQ(after.sa_handler, before.sa_handler);
}

TEST(StopSignalDeathTest, ASecondSignalKillsAStuckRun) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        ClearStop();
        ScopedStopHandlers handlers;
        std::raise(SIGINT);  // first: a clean stop is requested
        std::raise(SIGINT);  // second: the default action, the process dies
        std::exit(0);
      },
      ::testing::KilledBySignal(SIGINT), "");
}

}  // namespace
}  // namespace pointguard::app
