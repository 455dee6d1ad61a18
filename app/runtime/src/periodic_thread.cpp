#include "pointguard/app/runtime/periodic_thread.h"

namespace pointguard::app {

PeriodicThread::PeriodicThread(LoopOptions loop, RealtimeOptions realtime, TickFunction on_tick,
                               const std::atomic<bool>& stop)
    : loop_(clock_, loop) {
  thread_ = std::thread([this, realtime, on_tick = std::move(on_tick), &stop] {
    realtime_ = ApplyRealtime(realtime);
    loop_.Run(on_tick, stop);
    RevertRealtime(realtime_);
  });
}

PeriodicThread::~PeriodicThread() { Join(); }

void PeriodicThread::Join() {
  if (thread_.joinable()) thread_.join();
}

}  // namespace pointguard::app
