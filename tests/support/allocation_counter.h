#pragma once
// Counts heap allocations, to prove that a hot path (the 200 Hz step, the control loop, the
// runtime's queues) allocates nothing after set-up. allocation_counter.cpp interposes malloc,
// calloc and realloc for the whole test binary (operator new, Eigen and the C library all end
// up there) and counts per thread; a binary that uses this header compiles that file in.
#include <cstdint>

#ifdef EIGEN_RUNTIME_NO_MALLOC  // the suites of Eigen code (control and above); runtime has no Eigen
#include <Eigen/Core>
#endif

namespace pointguard::testing {

// Allocations the calling thread has made since it started.
std::int64_t ThreadAllocations();

// Counts the calling thread's allocations while alive. With `eigen_guard`, Eigen's own
// malloc guard is engaged as well (it asserts in builds with assertions, where the code under
// test defines EIGEN_RUNTIME_NO_MALLOC).
class AllocationCounter {
 public:
  explicit AllocationCounter(bool eigen_guard = true) : start_(ThreadAllocations()) { SetEigenGuard(eigen_guard); }
  ~AllocationCounter() { Stop(); }
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  // The count so far; disengages Eigen's guard. Later calls return the same count.
  std::int64_t Stop() {
    if (!stopped_) {
      SetEigenGuard(false);
      count_ = ThreadAllocations() - start_;
      stopped_ = true;
    }
    return count_;
  }

 private:
  static void SetEigenGuard([[maybe_unused]] bool on) {
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(!on);
#endif
  }
  std::int64_t start_ = 0;
  std::int64_t count_ = 0;
  bool stopped_ = false;
};

}  // namespace pointguard::testing
