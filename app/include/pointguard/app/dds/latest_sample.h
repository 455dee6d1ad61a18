#pragma once
// A single-producer, single-consumer mailbox that always holds the latest value (a triple
// buffer): the producer never waits and never fails, the consumer takes the newest value and
// skips the ones it missed. For streams where only the current state matters (visualisation),
// unlike SpscQueue, which keeps every sample and refuses new ones when full.
#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace pointguard::app::dds {

template <typename T>
class LatestSample {
  // A hand-off is one copy of fixed-size data (Eigen's fixed-size types copy without
  // allocating, though the language does not call them trivially copyable).
  static_assert(std::is_copy_assignable_v<T>, "a hand-off is one copy");

 public:
  // Producer: copies `value` in and makes it the latest. Never blocks or allocates.
  void Push(const T& value) noexcept {
    slots_[back_] = value;
    back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & kIndex;
  }
  // Consumer: true when a value newer than the last taken one arrived; it is then in value().
  bool Take() noexcept {
    if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return true;
  }
  const T& value() const noexcept { return slots_[front_]; }

 private:
  static constexpr std::uint8_t kIndex = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;
  std::array<T, 3> slots_{};
  std::uint8_t back_ = 0;                // the producer's slot
  std::atomic<std::uint8_t> middle_{1};  // the hand-over slot, with kFresh once written
  std::uint8_t front_ = 2;               // the consumer's slot
};

}  // namespace pointguard::app::dds
