// Counts the calling thread's heap allocations for view_tests (operator new replaced for the
// binary), to prove the control thread's hand-off allocates nothing.
#include <cstdint>
#include <cstdlib>
#include <new>

#include "app/view/thread_allocations.h"

namespace {
thread_local std::int64_t t_allocations = 0;
void* CountedAllocate(std::size_t size) {
  ++t_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return CountedAllocate(size); }
void* operator new[](std::size_t size) { return CountedAllocate(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace pointguard::app::view::testing {
std::int64_t ThreadAllocations() { return t_allocations; }
}  // namespace pointguard::app::view::testing
