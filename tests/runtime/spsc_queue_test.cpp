// The lock-free SPSC queue shared by the DDS bridge and the runtime.
#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

#include "pointguard/app/runtime/spsc_queue.h"

namespace pointguard::app {
namespace {

TEST(SpscQueue, IsFifoAndReportsFullAndEmpty) {
  SpscQueue<int> queue(3);
  EXPECT_EQ(queue.Capacity(), 3u);
  int out = -1;
  EXPECT_FALSE(queue.TryPop(&out));
  EXPECT_EQ(out, -1) << "a failed pop leaves the output alone";
  EXPECT_TRUE(queue.TryPush(1));
  EXPECT_TRUE(queue.TryPush(2));
  EXPECT_TRUE(queue.TryPush(3));
  EXPECT_FALSE(queue.TryPush(4)) << "full at capacity";
  EXPECT_EQ(queue.Size(), 3u);
  ASSERT_TRUE(queue.TryPop(&out));
  EXPECT_EQ(out, 1);
  EXPECT_TRUE(queue.TryPush(4)) << "a pop frees a slot";
  for (int expected : {2, 3, 4}) {
    ASSERT_NE(queue.Front(), nullptr);
    EXPECT_EQ(*queue.Front(), expected);
    queue.Pop();
  }
  EXPECT_EQ(queue.Front(), nullptr);
  EXPECT_EQ(queue.Size(), 0u);
}

TEST(SpscQueue, ZeroCapacityIsRefused) {
  EXPECT_THROW(SpscQueue<int>(0), std::invalid_argument);
}

TEST(SpscQueue, TwoThreadsSeeEveryElementOnceAndInOrder) {
  constexpr std::uint64_t kCount = 200'000;
  SpscQueue<std::uint64_t> queue(16);  // small: the producer hits "full" often
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount;) {
      if (queue.TryPush(i)) ++i;
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t out = 0;
  bool in_order = true;
  while (expected < kCount) {
    if (!queue.TryPop(&out)) continue;
    in_order = in_order && out == expected;
    ++expected;
  }
  producer.join();
  EXPECT_TRUE(in_order) << "elements must arrive exactly once, in push order";
  EXPECT_FALSE(queue.TryPop(&out));
}

}  // namespace
}  // namespace pointguard::app
