#include "pointguard/app/runtime/realtime.h"

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace pointguard::app {
namespace {
// Touches this much of the calling thread's stack once memory is locked, so the first deep
// call in the loop does not page-fault it in (the usual PREEMPT_RT practice).
constexpr std::size_t kStackPrefaultBytes = 256 * 1024;

void PrefaultStack() {
  unsigned char stack[kStackPrefaultBytes];
  volatile unsigned char* page = stack;  // volatile stores: the compiler cannot drop them
  for (std::size_t i = 0; i < kStackPrefaultBytes; i += 4096) page[i] = 0;
}
}  // namespace

std::string RealtimeReport::Describe() const {
  const auto part = [](bool requested, bool granted, const std::string& detail) {
    if (!requested) return std::string("not requested");
    return granted ? std::string("granted") : "refused (" + detail + ")";
  };
  return "SCHED_FIFO " + std::to_string(fifo_priority) + ": " +
         part(fifo_requested, fifo_granted, fifo_detail) +
         "; mlockall: " + part(mlock_requested, mlock_granted, mlock_detail);
}

RealtimeReport ApplyRealtime(const RealtimeOptions& options) {
  RealtimeReport report;
  report.fifo_requested = options.fifo;
  report.fifo_priority = options.fifo ? options.fifo_priority : 0;
  if (options.fifo) {
    const int lowest = sched_get_priority_min(SCHED_FIFO);
    const int highest = sched_get_priority_max(SCHED_FIFO);
    if (options.fifo_priority < lowest || options.fifo_priority > highest) {
      report.fifo_detail = "priority " + std::to_string(options.fifo_priority) +
                           " outside [" + std::to_string(lowest) + ", " +
                           std::to_string(highest) + "]";
    } else {
      sched_param param{};
      param.sched_priority = options.fifo_priority;
      const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
      report.fifo_granted = error == 0;
      if (error != 0) report.fifo_detail = std::strerror(error);
    }
  }
  report.mlock_requested = options.lock_memory;
  if (options.lock_memory) {
    report.mlock_granted = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    if (report.mlock_granted) {
      PrefaultStack();
    } else {
      report.mlock_detail = std::strerror(errno);
    }
  }
  return report;
}

void ConfigureSteadyStateAllocator() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's maximum on 64-bit; larger blocks still map
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

void RevertRealtime(const RealtimeReport& report) {
  if (report.fifo_granted) {
    sched_param param{};
    param.sched_priority = 0;
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
  }
  if (report.mlock_granted) munlockall();
}

}  // namespace pointguard::app
