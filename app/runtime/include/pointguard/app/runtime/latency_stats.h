#pragma once
// Wake-up lateness statistics of a periodic loop: 1 us bins up to kRangeNs (binned_quantiles.h),
// so the median and p99 are exact to 1 us for any run length.
#include <cstdint>

#include "pointguard/app/runtime/binned_quantiles.h"

namespace pointguard::app {

class LatencyStats : public BinnedQuantiles {
 public:
  static constexpr std::int64_t kBinNs = 1'000;         // [ns] histogram resolution
  static constexpr std::int64_t kRangeNs = 20'000'000;  // [ns] samples above go to overflow

  LatencyStats() : BinnedQuantiles(kBinNs, kRangeNs) {}

  std::int64_t max_ns() const { return max(); }
  double mean_ns() const { return mean(); }  // 2^63 ns of summed lateness is 292 years
  std::int64_t QuantileNs(double q) const { return Quantile(q); }
  std::int64_t median_ns() const { return Quantile(0.5); }
  std::int64_t p99_ns() const { return Quantile(0.99); }
};

}  // namespace pointguard::app
