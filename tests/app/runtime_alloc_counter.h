#pragma once
// Counts heap allocations made by the calling thread (operator new is replaced in
// loop_test.cpp for the whole app_tests binary), to prove hot paths allocate nothing.
#include <cstdint>

namespace pointguard::app::testing {
std::int64_t ThreadAllocations();
}  // namespace pointguard::app::testing
