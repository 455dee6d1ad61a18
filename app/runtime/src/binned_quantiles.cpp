#include "pointguard/app/runtime/binned_quantiles.h"

#include <algorithm>
#include <cmath>

namespace pointguard::app {

BinnedQuantiles::BinnedQuantiles(std::int64_t bin, std::int64_t range)
    : bin_(bin), bins_(static_cast<std::size_t>(range / bin), 0) {}

void BinnedQuantiles::Add(std::int64_t sample) {
  sample = std::max<std::int64_t>(sample, 0);
  const auto i = static_cast<std::size_t>(sample / bin_);
  if (i >= bins_.size()) {
    ++overflow_;
  } else {
    ++bins_[i];
  }
  ++count_;
  sum_ += sample;
  max_ = std::max(max_, sample);
}

void BinnedQuantiles::Reset() {
  std::fill(bins_.begin(), bins_.end(), 0);
  overflow_ = count_ = max_ = sum_ = 0;
}

double BinnedQuantiles::mean() const {
  return count_ == 0 ? 0.0 : static_cast<double>(sum_) / static_cast<double>(count_);
}

std::int64_t BinnedQuantiles::Quantile(double q) const {
  if (count_ == 0) return 0;
  q = std::clamp(q, 0.0, 1.0);
  // The rank of the q-quantile among the sorted samples, 1-based (nearest-rank definition).
  const auto rank = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(q * static_cast<double>(count_))));
  std::int64_t seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (seen >= rank) return std::min(static_cast<std::int64_t>(i + 1) * bin_, max_);
  }
  return max_;  // the rank falls in the overflow
}

}  // namespace pointguard::app
