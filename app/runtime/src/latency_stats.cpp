#include "pointguard/app/runtime/latency_stats.h"

#include <algorithm>
#include <cmath>

namespace pointguard::app {

LatencyStats::LatencyStats() : bins_(static_cast<std::size_t>(kRangeNs / kBinNs), 0) {}

void LatencyStats::Add(std::int64_t sample_ns) {
  sample_ns = std::max<std::int64_t>(sample_ns, 0);
  if (sample_ns >= kRangeNs) {
    ++overflow_;
  } else {
    ++bins_[static_cast<std::size_t>(sample_ns / kBinNs)];
  }
  ++count_;
  sum_ns_ += sample_ns;
  max_ns_ = std::max(max_ns_, sample_ns);
}

void LatencyStats::Reset() {
  std::fill(bins_.begin(), bins_.end(), 0);
  overflow_ = count_ = max_ns_ = sum_ns_ = 0;
}

double LatencyStats::mean_ns() const {
  return count_ == 0 ? 0.0 : static_cast<double>(sum_ns_) / static_cast<double>(count_);
}

std::int64_t LatencyStats::QuantileNs(double q) const {
  if (count_ == 0) return 0;
  q = std::clamp(q, 0.0, 1.0);
  // The rank of the q-quantile among the sorted samples, 1-based (nearest-rank definition).
  const auto rank = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::ceil(q * static_cast<double>(count_))));
  std::int64_t seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (seen >= rank) {
      return std::min(static_cast<std::int64_t>(i + 1) * kBinNs, max_ns_);
    }
  }
  return max_ns_;  // the rank falls in the overflow
}

}  // namespace pointguard::app
