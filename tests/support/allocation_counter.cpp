// The counting allocator of allocation_counter.h: every allocation counted for the calling
// thread. Normally malloc, calloc and realloc are interposed and served by glibc; under ASan or
// TSan the sanitizer owns malloc (replacing it stops its runtime before main), so its allocator
// hook counts instead (it sees malloc, calloc, realloc and operator new alike).
#include "support/allocation_counter.h"

#include <cstddef>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define POINTGUARD_SANITIZER_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define POINTGUARD_SANITIZER_ALLOCATOR 1
#endif
#endif

namespace {
thread_local std::int64_t t_allocations = 0;  // trivial: no allocation on first use
}  // namespace

#if defined(POINTGUARD_SANITIZER_ALLOCATOR)
#include <sanitizer/allocator_interface.h>
namespace {
void CountingHook(const volatile void*, std::size_t) { ++t_allocations; }
void IgnoreFree(const volatile void*) {}
// Both hooks or none: the sanitizer refuses a null free hook (and returns 0), which left the
// counter at zero under ASan and TSan until the counter's own self-tests caught it.
const int kHookInstalled = __sanitizer_install_malloc_and_free_hooks(CountingHook, IgnoreFree);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);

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
#endif

namespace pointguard::testing {
std::int64_t ThreadAllocations() {
#if defined(POINTGUARD_SANITIZER_ALLOCATOR)
  if (kHookInstalled == 0) std::abort();  // a counter that cannot count would pass every test
#endif
  return t_allocations;
}
}  // namespace pointguard::testing
