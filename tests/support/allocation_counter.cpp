// The counting allocator of allocation_counter.h: malloc, calloc and realloc interposed for
// the test binary, each counted for the calling thread and then served by glibc.
#include "support/allocation_counter.h"

#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
}

namespace {
thread_local std::int64_t t_allocations = 0;  // trivial: no allocation on first use
}  // namespace

extern "C" {
void* malloc(std::size_t size) noexcept {
  ++t_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  ++t_allocations;
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  ++t_allocations;
  return __libc_realloc(pointer, size);
}
}

namespace pointguard::testing {
std::int64_t ThreadAllocations() { return t_allocations; }
}  // namespace pointguard::testing
