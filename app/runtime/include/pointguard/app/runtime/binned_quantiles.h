#pragma once
// Quantiles of a long stream of non-negative integer samples, recorded without allocating per
// sample: a fixed histogram of `bin`-wide bins up to `range`, an overflow count and the exact
// maximum. Quantiles are exact to one bin for any run length; the memory is sized once in the
// constructor.
#include <cstdint>
#include <vector>

namespace pointguard::app {

class BinnedQuantiles {
 public:
  // bin > 0 and range >= bin, in the samples' unit.
  BinnedQuantiles(std::int64_t bin, std::int64_t range);

  // Records one sample; negative samples count as 0. Never allocates.
  void Add(std::int64_t sample);
  void Reset();

  std::int64_t count() const { return count_; }
  std::int64_t max() const { return max_; }
  double mean() const;
  // The q-quantile, q in [0, 1] (nearest rank), as the upper edge of the bin holding it, capped
  // at the maximum; samples in the overflow report the maximum. 0 when there are no samples.
  std::int64_t Quantile(double q) const;

 private:
  std::int64_t bin_;
  std::vector<std::uint32_t> bins_;  // bins_[i]: samples in [i, i+1) * bin_
  std::int64_t overflow_ = 0;        // samples >= range
  std::int64_t count_ = 0;
  std::int64_t max_ = 0;
  std::int64_t sum_ = 0;
};

}  // namespace pointguard::app
