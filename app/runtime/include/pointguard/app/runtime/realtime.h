#pragma once
// Optional real-time set-up of the control thread: SCHED_FIFO and mlockall.
//
// Both need privileges (CAP_SYS_NICE / CAP_IPC_LOCK or an rlimit) that a user account or a
// container may not have. Each is tried separately; the report says which was granted and,
// when not, why (the errno text), so that a run's summary states the conditions it ran under.
// A refusal is not an error: the loop runs under SCHED_OTHER with the same code.
#include <string>

namespace pointguard::app {

struct RealtimeOptions {
  bool fifo = true;        // try SCHED_FIFO for the calling thread
  int fifo_priority = 80;  // 1..99; below the kernel's own threaded IRQ handlers (50 is
                           // their default, but on a PREEMPT_RT kernel they would preempt us)
  bool lock_memory = true; // try mlockall(MCL_CURRENT | MCL_FUTURE) and prefault 256 KiB of
                           // the calling thread's stack: no page faults in the loop later
};

// What was asked for and what was granted. Invariant: `*_granted` implies `*_requested`;
// `*_detail` is empty when granted or not requested, else the reason for the refusal.
struct RealtimeReport {
  bool fifo_requested = false;
  bool fifo_granted = false;
  int fifo_priority = 0;
  std::string fifo_detail{};
  bool mlock_requested = false;
  bool mlock_granted = false;
  std::string mlock_detail{};

  // One line for the console, e.g. "SCHED_FIFO 80: granted; mlockall: refused (Operation
  // not permitted)".
  std::string Describe() const;
};

// Applies the options to the calling thread (SCHED_FIFO) and the process (mlockall).
RealtimeReport ApplyRealtime(const RealtimeOptions& options);

// glibc malloc for a process that handles the same large buffers frame after frame: blocks up
// to 32 MiB come from the heap, and up to 256 MiB of freed heap stays mapped instead of being
// returned to the kernel. By default each ~1-2 MB image or video buffer is unmapped when freed
// and faulted in page by page when the next frame allocates it again: that was half of a
// lockstep dataset run with video (bench_pipeline). It is also what a locked-memory real-time
// loop needs: memory, once touched, stays. Process-wide; call once at start-up.
void ConfigureSteadyStateAllocator();

// Undoes ApplyRealtime for the calling thread and the process (SCHED_OTHER, munlockall),
// so a program can drop privileges after the real-time part of a run.
void RevertRealtime(const RealtimeReport& report);

}  // namespace pointguard::app
