#pragma once
// A bounded, lock-free single-producer single-consumer queue (Lamport ring with cached
// indices, as in rigtorp/SPSCQueue and folly's ProducerConsumerQueue).
//
// All storage is allocated in the constructor; TryPush and TryPop never allocate, never
// block and never throw, given a T whose copy assignment does not throw (plain structs and
// Eigen's fixed-size types, which are not marked noexcept but cannot throw). Exactly one
// thread may push and exactly one (other) thread may pop; Size() may be read from either.
#include <atomic>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <type_traits>

namespace pointguard::app {

template <typename T>
class SpscQueue {
  static_assert(std::is_copy_assignable_v<T> && std::is_default_constructible_v<T>,
                "slots are default-constructed once and copy-assigned on push and pop");

 public:
  // Holds up to `capacity` elements (>= 1). Throws std::invalid_argument for 0.
  explicit SpscQueue(std::size_t capacity)
      : capacity_(capacity + 1),  // one slot stays empty to tell full from empty
        slots_(capacity > 0 ? std::make_unique<T[]>(capacity + 1) : nullptr) {
    if (capacity == 0) throw std::invalid_argument("SpscQueue: capacity must be at least 1");
  }

  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  // Producer. False when the queue is full; the element is then not queued.
  bool TryPush(const T& value) noexcept {
    const std::size_t write = write_.load(std::memory_order_relaxed);
    const std::size_t next = Next(write);
    if (next == read_cached_) {
      read_cached_ = read_.load(std::memory_order_acquire);
      if (next == read_cached_) return false;
    }
    slots_[write] = value;
    write_.store(next, std::memory_order_release);
    return true;
  }

  // Consumer. False when the queue is empty; *out is then unchanged.
  bool TryPop(T* out) noexcept {
    const std::size_t read = read_.load(std::memory_order_relaxed);
    if (read == write_cached_) {
      write_cached_ = write_.load(std::memory_order_acquire);
      if (read == write_cached_) return false;
    }
    *out = slots_[read];
    read_.store(Next(read), std::memory_order_release);
    return true;
  }

  // Consumer. The oldest element, or nullptr when empty; valid until the next Pop().
  const T* Front() noexcept {
    const std::size_t read = read_.load(std::memory_order_relaxed);
    if (read == write_cached_) {
      write_cached_ = write_.load(std::memory_order_acquire);
      if (read == write_cached_) return nullptr;
    }
    return &slots_[read];
  }

  // Consumer. Drops the element Front() returned; requires a non-empty queue.
  void Pop() noexcept {
    const std::size_t read = read_.load(std::memory_order_relaxed);
    read_.store(Next(read), std::memory_order_release);
  }

  // Either thread; exact only when the other thread is idle.
  std::size_t Size() const noexcept {
    const std::size_t write = write_.load(std::memory_order_acquire);
    const std::size_t read = read_.load(std::memory_order_acquire);
    return write >= read ? write - read : write + capacity_ - read;
  }

  std::size_t Capacity() const noexcept { return capacity_ - 1; }

 private:
  std::size_t Next(std::size_t index) const noexcept {
    return index + 1 == capacity_ ? 0 : index + 1;
  }

  // Producer and consumer indices live on separate cache lines, each beside the copy of
  // the other's index that its owner caches, so the hot path rarely touches shared lines.
  static constexpr std::size_t kLine = 64;
  const std::size_t capacity_;
  const std::unique_ptr<T[]> slots_;
  alignas(kLine) std::atomic<std::size_t> write_{0};
  std::size_t read_cached_ = 0;  // producer's view of read_
  alignas(kLine) std::atomic<std::size_t> read_{0};
  std::size_t write_cached_ = 0;  // consumer's view of write_
};

}  // namespace pointguard::app
