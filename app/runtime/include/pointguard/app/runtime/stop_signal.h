#pragma once
// Clean stops on SIGINT and SIGTERM.
//
// The handler only stores to a lock-free atomic (async-signal-safe); every loop of a run
// polls StopRequested() and returns normally, so recorders flush, videos finalise and DDS
// entities are deleted by ordinary destructors: nothing recorded so far is lost. A second
// signal while a stop is pending restores the default action and re-raises it, so a stuck
// run can still be killed with a second Ctrl-C.
//
// The handlers are installed without SA_RESTART, so a blocking sleep (clock_nanosleep)
// in the thread that takes the signal returns early; other threads see the flag at their
// next wake-up, at most one period later.
#include <atomic>
#include <csignal>

namespace pointguard::app {

// True once SIGINT/SIGTERM arrived or RequestStop() was called.
bool StopRequested();
// The signal that requested the stop, or 0 (none, or RequestStop()).
int StopSignal();
// Requests a stop from ordinary code (end of input, fatal error in another thread).
void RequestStop();
// Clears the flag; for tests and for programs that run several runs in sequence.
void ClearStop();
// The flag itself, for code that wants to hold a reference to what it polls.
const std::atomic<bool>& StopFlag();

// Installs the SIGINT and SIGTERM handlers for its lifetime and restores the previous
// actions on destruction. Construct one in main-like code before starting threads.
class ScopedStopHandlers {
 public:
  ScopedStopHandlers();
  ~ScopedStopHandlers();
  ScopedStopHandlers(const ScopedStopHandlers&) = delete;
  ScopedStopHandlers& operator=(const ScopedStopHandlers&) = delete;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

}  // namespace pointguard::app
