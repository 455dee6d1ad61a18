#include "pointguard/app/runtime/stop_signal.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace pointguard::app {
namespace {

// Lock-free atomics are the only shared state a signal handler may touch (C++17 [support.signal]).
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "the stop flag must be lock-free to be written from a signal handler");

extern "C" void HandleStopSignal(int signal_number) {
  if (g_stop.exchange(true)) {
    // Second signal: the first stop did not finish; fall back to the default action.
    std::signal(signal_number, SIG_DFL);  // signal() and raise() are async-signal-safe
    std::raise(signal_number);
    return;
  }
  g_signal.store(signal_number);
}

void Install(int signal_number, struct sigaction* previous) {
  struct sigaction action {};
  action.sa_handler = HandleStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: interrupted sleeps return so the flag is seen early
  if (sigaction(signal_number, &action, previous) != 0) {
    throw std::runtime_error(std::string("sigaction(") + strsignal(signal_number) +
                             "): " + std::strerror(errno));
  }
}

}  // namespace

bool StopRequested() { return g_stop.load(std::memory_order_relaxed); }
int StopSignal() { return g_signal.load(); }
void RequestStop() { g_stop.store(true); }
void ClearStop() {
  g_stop.store(false);
  g_signal.store(0);
}
const std::atomic<bool>& StopFlag() { return g_stop; }

ScopedStopHandlers::ScopedStopHandlers() {
  Install(SIGINT, &previous_int_);
  try {
    Install(SIGTERM, &previous_term_);
  } catch (...) {
    sigaction(SIGINT, &previous_int_, nullptr);
    throw;
  }
}

ScopedStopHandlers::~ScopedStopHandlers() {
  sigaction(SIGTERM, &previous_term_, nullptr);
  sigaction(SIGINT, &previous_int_, nullptr);
}

}  // namespace pointguard::app
