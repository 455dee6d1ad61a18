#pragma once
// Where the targets really were, for the run's statistics (never for the control): the sim's
// target motion, or a dataset's ground truth and corner visibility.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "pointguard/app/record/recorder.h"
#include "run_setup.h"

namespace pointguard::app {

// The truth of one rendered frame.
FrameTruth SimTruth(const SimCapture& capture);
// The truth of the dataset frame at t_ns (nothing for a run without a dataset).
FrameTruth DatasetTruth(const RunSetup& s, std::int64_t t_ns);

// The true targets in W at a control tick: the sim's motion, or the dataset's latest truth.
class TickTruth {
 public:
  explicit TickTruth(const RunSetup& s) : s_(s) {}
  std::array<std::optional<Eigen::Vector3d>, 2> At(std::int64_t t_ns);

 private:
  const RunSetup& s_;
  std::size_t next_ = 0;
  std::array<std::optional<Eigen::Vector3d>, 2> last_;
};

}  // namespace pointguard::app
