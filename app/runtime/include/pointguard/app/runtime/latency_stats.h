#pragma once
// Wake-up lateness statistics of a periodic loop, recorded without allocating per sample.
//
// A fixed histogram of 1 us bins up to kRangeNs, plus an overflow count and the exact
// maximum: the median and p99 are exact to one bin (1 us) for any run length, and the
// memory is sized once in the constructor.
#include <cstdint>
#include <vector>

namespace pointguard::app {

class LatencyStats {
 public:
  static constexpr std::int64_t kBinNs = 1'000;           // [ns] histogram resolution
  static constexpr std::int64_t kRangeNs = 20'000'000;    // [ns] samples above go to overflow

  LatencyStats();

  // Records one sample [ns]; negative samples (early wake-ups) count as 0. Never allocates.
  void Add(std::int64_t sample_ns);
  void Reset();

  std::int64_t count() const { return count_; }
  std::int64_t max_ns() const { return max_ns_; }
  // Mean [ns] of the samples.
  double mean_ns() const;
  // The q-quantile [ns], q in [0, 1], as the upper edge of the bin holding it, capped at the
  // maximum; samples in the overflow report the maximum. 0 when there are no samples.
  std::int64_t QuantileNs(double q) const;
  std::int64_t median_ns() const { return QuantileNs(0.5); }
  std::int64_t p99_ns() const { return QuantileNs(0.99); }

 private:
  std::vector<std::uint32_t> bins_;  // bins_[i]: samples in [i, i+1) * kBinNs
  std::int64_t overflow_ = 0;        // samples >= kRangeNs
  std::int64_t count_ = 0;
  std::int64_t max_ns_ = 0;          // [ns]
  std::int64_t sum_ns_ = 0;          // [ns]; 2^63 ns is 292 years of lateness
};

}  // namespace pointguard::app
