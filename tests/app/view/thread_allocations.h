#pragma once
#include <cstdint>

namespace pointguard::app::view::testing {
// Heap allocations the calling thread has made so far (thread_allocations.cpp).
std::int64_t ThreadAllocations();
}  // namespace pointguard::app::view::testing
